#!/usr/bin/env bash
# The whole test suite (fast and slow tests) in the project's own virtual environment.
# Extra arguments go to pytest, e.g. `scripts/test.sh -m "not slow"` for the fast suite.
# The slow tests need headless Chromium: scripts/_browser.sh installs Debian's when missing.
source "$(dirname "$0")/_venv.sh"
source "$(dirname "$0")/_browser.sh"
exec python -m pytest "$@"
