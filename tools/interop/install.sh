#!/bin/sh
# install.sh — install the real 3MF clients that tessera-io's interop tests run
# (crates/tessera-io/tests/interop.rs), on Debian/Ubuntu. Idempotent: installs only what is
# missing, so CI can call it on every run.
#
#   lib3mf     the 3MF Consortium's reader, PyPI `lib3mf` (+ numpy), for shared/tools/check3mf.py,
#              installed for `${TESSERA_PYTHON:-python3}` (the interpreter the tests call);
#   PrusaSlicer  Debian package `prusa-slicer` (CLI used headless by prusaslicer_probe.sh);
#   libSavitar   Debian package `python3-savitar` (Cura's 3MF parser), for /usr/bin/python3.
#
# Usage: sh tools/interop/install.sh        (as root, or with sudo available)
# Then:  cargo test -p tessera-io --test interop
set -eu

PY="${TESSERA_PYTHON:-python3}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi

apt_pkgs=""
command -v prusa-slicer >/dev/null 2>&1 || apt_pkgs="$apt_pkgs prusa-slicer"
/usr/bin/python3 -c "import Savitar" >/dev/null 2>&1 || apt_pkgs="$apt_pkgs python3-savitar"
command -v "$PY" >/dev/null 2>&1 || apt_pkgs="$apt_pkgs python3 python3-pip"
if [ -n "$apt_pkgs" ] && ! "$PY" -m pip --version >/dev/null 2>&1; then
  apt_pkgs="$apt_pkgs python3-pip"
fi

if [ -n "$apt_pkgs" ]; then
  echo "interop/install.sh: apt-get install$apt_pkgs"
  $SUDO apt-get update -qq
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $apt_pkgs >/dev/null
fi

if ! "$PY" -c "import lib3mf" >/dev/null 2>&1; then
  if ! "$PY" -m pip --version >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3-pip >/dev/null
  fi
  echo "interop/install.sh: pip install lib3mf numpy (for $PY)"
  # Debian's own python3 is "externally managed" (PEP 668): fall back to the explicit flag.
  "$PY" -m pip install --quiet --disable-pip-version-check lib3mf numpy 2>/dev/null \
    || "$PY" -m pip install --quiet --disable-pip-version-check --break-system-packages lib3mf numpy
fi

# Verify, and say what is there.
fail=0
"$PY" -c "import lib3mf; w = lib3mf.get_wrapper(); print('lib3mf', '.'.join(map(str, w.GetLibraryVersion()[:3])))" \
  || { echo "interop/install.sh: lib3mf is still missing for $PY" >&2; fail=1; }
if command -v prusa-slicer >/dev/null 2>&1; then
  prusa-slicer --help 2>/dev/null | grep -m 1 '^PrusaSlicer' || true
else
  echo "interop/install.sh: prusa-slicer is still missing" >&2; fail=1
fi
/usr/bin/python3 -c "import Savitar; print('libSavitar (python3-savitar) OK')" \
  || { echo "interop/install.sh: python3-savitar is still missing" >&2; fail=1; }
exit $fail
