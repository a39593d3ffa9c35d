#!/bin/sh
# install.sh — install what the optional tests need, without touching the system Python:
#
#   (default)  lib3mf + numpy into the project-local venv .venv-interop (the 3MF Consortium's
#              reader, for ../shared/tools/check3mf.py);
#   --apt      also Debian packages: prusa-slicer (its CLI, run headless) and python3-savitar
#              (Cura's 3MF parser, for /usr/bin/python3) — uses apt-get (root or sudo);
#   --peers    also the peer programs' venv .venv-peers (manifold3d + numpy, for the cut
#              oracle test and the benchmark scripts).
#
# Idempotent: installs only what is missing. CI calls `sh tools/interop/install.sh --apt
# --peers`. The build probe (tools/probe/build_probe.rs) finds what is installed; after
# installing by hand, `touch tools/probe/build_probe.rs` so the next build probes again.
set -eu
cd "$(dirname "$0")/../.."

APT=0
PEERS=0
for a in "$@"; do
  case "$a" in
    --apt) APT=1 ;;
    --peers) PEERS=1 ;;
    *) echo "install.sh: unknown option $a (use --apt, --peers)" >&2; exit 2 ;;
  esac
done

PY="${TESSERA_BASE_PYTHON:-python3}"

if [ "$APT" = 1 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  apt_pkgs=""
  command -v prusa-slicer >/dev/null 2>&1 || apt_pkgs="$apt_pkgs prusa-slicer"
  /usr/bin/python3 -c "import Savitar" >/dev/null 2>&1 || apt_pkgs="$apt_pkgs python3-savitar"
  "$PY" -m venv --help >/dev/null 2>&1 || apt_pkgs="$apt_pkgs python3-venv"
  if [ -n "$apt_pkgs" ]; then
    echo "install.sh: apt-get install$apt_pkgs"
    $SUDO apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $apt_pkgs >/dev/null
  fi
fi

venv() { # DIR PACKAGE... : a venv with these packages (pip install only when an import fails)
  dir=$1; shift
  [ -x "$dir/bin/python" ] || "$PY" -m venv "$dir"
  if ! "$dir/bin/python" -c "import $IMPORTS" >/dev/null 2>&1; then
    echo "install.sh: $dir: pip install $*"
    "$dir/bin/python" -m pip install --quiet --disable-pip-version-check "$@"
  fi
}

IMPORTS="lib3mf, numpy" venv .venv-interop lib3mf numpy
if [ "$PEERS" = 1 ]; then
  # the versions pinned in ../shared/peers/requirements.txt, where it is there
  req=../shared/peers/requirements.txt
  nump="numpy"; man="manifold3d"
  if [ -f "$req" ]; then
    nump=$(grep '^numpy==' "$req" || echo numpy)
    man=$(grep '^manifold3d==' "$req" || echo manifold3d)
  fi
  IMPORTS="manifold3d, numpy" venv .venv-peers "$nump" "$man"
fi

# Verify, and say what is there.
fail=0
.venv-interop/bin/python -c "import lib3mf; w = lib3mf.get_wrapper(); print('lib3mf', '.'.join(map(str, w.GetLibraryVersion()[:3])))" \
  || { echo "install.sh: lib3mf is still missing in .venv-interop" >&2; fail=1; }
if [ "$APT" = 1 ]; then
  command -v prusa-slicer >/dev/null 2>&1 \
    && { prusa-slicer --help 2>/dev/null | grep -m 1 '^PrusaSlicer' || true; } \
    || { echo "install.sh: prusa-slicer is still missing" >&2; fail=1; }
  /usr/bin/python3 -c "import Savitar; print('libSavitar (python3-savitar) OK')" \
    || { echo "install.sh: python3-savitar is still missing" >&2; fail=1; }
fi
if [ "$PEERS" = 1 ]; then
  .venv-peers/bin/python -c "import manifold3d; print('manifold3d OK')" \
    || { echo "install.sh: manifold3d is still missing in .venv-peers" >&2; fail=1; }
fi
exit $fail
