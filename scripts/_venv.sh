# Sourced by scripts/main.sh and scripts/test.sh: create or refresh the project's own
# virtual environment (.venv, Python 3.11) so that nothing is installed by hand.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${PUSHREC_VENV:-$ROOT/.venv}"
PY="${PYTHON:-$(command -v python3.11 || command -v python3)}"
if ! "$PY" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
  echo "pushrec-cosim needs Python 3.11 (pybullet ships wheels up to 3.11); found $("$PY" --version)" >&2
  exit 2
fi
stamp="$VENV/.pushrec-installed"
want="$(cat "$ROOT/pyproject.toml" | sha256sum | cut -d' ' -f1)"
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setting up $VENV (first run or pyproject.toml changed) ..." >&2
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2
  "$VENV/bin/python" -m pip install -q -e "$ROOT[dev]" >&2
  echo "$want" > "$stamp"
fi
# WeasyPrint (PDF reports) loads pango, harfbuzz and fontconfig at import: install them
# from Debian's packages when they are missing (a fresh machine has apt and runs as root).
if ! "$VENV/bin/python" -c 'import weasyprint' >/dev/null 2>&1; then
  pkgs="libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz0b libfontconfig1 fonts-dejavu-core"
  sudo=""; [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null && sudo="sudo"
  if command -v apt-get >/dev/null; then
    echo "installing WeasyPrint's system libraries: $pkgs" >&2
    $sudo apt-get update -qq >&2 && $sudo apt-get install -y -qq --no-install-recommends $pkgs >&2
  fi
  "$VENV/bin/python" -c 'import weasyprint' >/dev/null 2>&1 || {
    echo "WeasyPrint cannot load its system libraries ($pkgs); install them" >&2; exit 2; }
fi
export PATH="$VENV/bin:$PATH"
cd "$ROOT"
