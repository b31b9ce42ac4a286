# Sourced by scripts/test.sh: the browser tests (tests/report/test_browser.py, slow) need
# headless Chromium. When the slow tests run (no `-m "not slow"` among the arguments) and
# `chromium` is missing, install Debian's package (root or sudo, apt-get); if that fails
# the tests skip and say why. PUSHREC_NO_BROWSER=1 skips the install.
_want_browser=1
for _a in "$@"; do
  case "$_a" in *"not slow"*) _want_browser=0 ;; esac
done
if [ "$_want_browser" = 1 ] && [ "${PUSHREC_NO_BROWSER:-0}" != 1 ] \
    && ! command -v chromium >/dev/null && command -v apt-get >/dev/null; then
  _sudo=""; [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null && _sudo="sudo"
  echo "installing Debian's chromium for the browser tests" >&2
  { $_sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
      $_sudo apt-get install -y -qq chromium; } >&2 \
    || echo "chromium could not be installed: the browser tests will skip" >&2
fi
unset _want_browser _a _sudo
