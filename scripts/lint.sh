#!/usr/bin/env bash
# Static checks in the project's own virtual environment: ruff (pycodestyle, pyflakes,
# isort, bugbear, pyupgrade, numpy and google-style docstring rules) on the package and the
# tests, then mypy on the package (configuration: [tool.ruff] and [tool.mypy] of
# pyproject.toml). Exit 0 only when both are clean; both run even if the first fails.
source "$(dirname "$0")/_venv.sh"
for tool in ruff mypy; do
  if ! command -v "$tool" >/dev/null; then
    echo "lint: $tool is not installed in $VENV (it belongs in the [dev] extra)" >&2
    exit 2
  fi
done
rc=0
ruff check pushrec_cosim tests || rc=1
mypy pushrec_cosim || rc=1
exit "$rc"
