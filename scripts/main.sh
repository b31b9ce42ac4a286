#!/usr/bin/env bash
# The main job, in the project's own virtual environment: reproduce the paper.
# Runs the three paper studies (Tables III-V) through the FMUs, compares every published
# value with its tolerance (the table is printed), and writes reports/paper.html and
# reports/paper.pdf. Results are recomputed each time (--rerun) so they match the code.
# A published value we miss is a finding, shown in the table and the report, not a failure
# of the job. The job fails (exit 1) when a run failed (an exception, a crashed worker) or
# the report cannot be produced, and exits 2 on bad input (e.g. PUSHREC_FMU_DIR).
# (`pushrec check` alone exits 1 on any miss: that is the regression guard.)
source "$(dirname "$0")/_venv.sh"
mkdir -p reports
pushrec model info
set +e
pushrec check --rerun --html reports/paper.html --pdf reports/paper.pdf
rc=$?
set -e
if [ "$rc" -gt 1 ]; then exit "$rc"; fi
[ -s reports/paper.html ] && [ -s reports/paper.pdf ] || { echo "no report written" >&2; exit 1; }
# failed runs, counted from the results just made (nothing is run again)
set +e
summary="$(pushrec check --json)"
rc=$?
set -e
if [ "$rc" -gt 1 ]; then exit "$rc"; fi
failed="$(printf '%s' "$summary" | python -c \
  'import json, sys; print(sum(s["failed_runs"] for s in json.load(sys.stdin)["studies"]))')"
if [ "$failed" -ne 0 ]; then
  echo "main: $failed run(s) failed (see the table's studies: pushrec study status results/NAME)" >&2
  exit 1
fi
echo "report: reports/paper.html, reports/paper.pdf"
