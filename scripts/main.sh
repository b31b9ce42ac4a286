#!/usr/bin/env bash
# The main job, in the project's own virtual environment: reproduce the paper.
# Runs the three paper studies (Tables III-V) through the FMUs, compares every published
# value with its tolerance, and writes reports/paper.html and reports/paper.pdf.
# Results are recomputed each time (--rerun) so that they always match the code.
# Exit code: 0 if every published value is matched within its tolerance, 1 if not.
source "$(dirname "$0")/_venv.sh"
mkdir -p reports
pushrec model info
pushrec check --rerun --html reports/paper.html --pdf reports/paper.pdf
