# Sourced by the test scripts: the virtual environment every Python check runs in, made on first
# use at $AIAUV_VENV (default target/venv) from $AIAUV_PYTHON (default python3). Nothing is
# installed into the system's Python, which a stock Debian or Ubuntu python3 refuses anyway
# (externally-managed-environment). Sets PY to the environment's interpreter and `pip_install`.
# Installs python3-venv with apt when the base Python cannot make an environment.
AIAUV_VENV=${AIAUV_VENV:-$PWD/target/venv}
if [ ! -x "$AIAUV_VENV/bin/python" ]; then
    base=${AIAUV_PYTHON:-python3}
    if ! "$base" -m venv "$AIAUV_VENV" >/dev/null 2>&1; then
        rm -rf "$AIAUV_VENV"
        # Debian and Ubuntu ship venv's pip bootstrap apart: python3-venv (python3.X-venv).
        ver=$("$base" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
        sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
        $sudo apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv "python$ver-venv" >/dev/null
        "$base" -m venv "$AIAUV_VENV"
    fi
fi
PY="$AIAUV_VENV/bin/python"
"$PY" -c 'import sys; assert sys.prefix != sys.base_prefix, "not a virtual environment"'
pip_install() {
    "$PY" -m pip install --quiet --disable-pip-version-check "$@"
}
export AIAUV_VENV PY
