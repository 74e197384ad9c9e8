#!/usr/bin/env bash
# Installs the system and Python tooling the comb pipeline's tests need:
#   - lavapipe (software Vulkan) + vulkan-tools, Xvfb/xauth for xvfb-run
#   - slurm-wlm + munge (a local Slurm cluster for the farm test) and ffmpeg (review movies); skipped
#     when COMB_SKIP_FARM=1 (README's first command: the main job needs none of them)
#   - a Python venv at <repo>/.venv with usd-core (pxr), OpenImageIO and the OpenEXR bindings (deep EXR checks)
#   - a second venv at <repo>/.venv-blender with Blender as the Python module bpy (it pins
#     numpy 1.x, which OpenImageIO's wheel does not take, hence its own venv); skipped when
#     COMB_SKIP_BLENDER=1 (a quick local setup: the Blender tests then say they were skipped)
# Idempotent: when everything is already there it only runs a few checks.
# Runs as root on Debian 12 (uses sudo for apt-get when not root).
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
VENV="$ROOT/.venv"

# Pinned PyPI versions (each ships manylinux x86_64 wheels for CPython 3.11).
USD_CORE_SPEC="${USD_CORE_SPEC:-usd-core==26.11}"
OIIO_SPEC="${OIIO_SPEC:-OpenImageIO==3.2.2.0}"
OPENEXR_SPEC="${OPENEXR_SPEC:-openexr==3.5.3}"
BPY_SPEC="${BPY_SPEC:-bpy==5.0.1}"
BLENDER_VENV="$ROOT/.venv-blender"

APT_PACKAGES=(
    mesa-vulkan-drivers # lavapipe software Vulkan ICD
    libvulkan1          # Vulkan loader
    vulkan-tools        # vulkaninfo
    xvfb                # Xvfb + xvfb-run
    xauth               # needed by xvfb-run
    python3-venv        # ensurepip for Debian's python3 -m venv
    # `comb view` (winit on X11 opens these with dlopen at run time; xvfb-run in the tests)
    libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon0 libxkbcommon-x11-0
    xdotool             # drives the viewer's mouse and keyboard in a test
)
# `comb farm`: a real one-node Slurm cluster in the tests (tools/slurm_test.sh), review movies
if [ "${COMB_SKIP_FARM:-0}" != "1" ]; then
    APT_PACKAGES+=(
        slurm-wlm munge # slurmctld, slurmd, sbatch, squeue; munged for their authentication
        ffmpeg          # H.264 review movie and contact sheet (comb farm collect --movie)
    )
fi

log() { printf '[setup] %s\n' "$*" >&2; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

# ---- Debian packages -------------------------------------------------------
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
    if ! dpkg -s "$pkg" 2>/dev/null | grep -q '^Status: install ok installed'; then
        missing+=("$pkg")
    fi
done
if [ "${#missing[@]}" -gt 0 ]; then
    log "installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends "${missing[@]}" >/dev/null
else
    log "Debian packages already installed"
fi

# ---- Python venv -------------------------------------------------------------
PY="$VENV/bin/python"
if [ ! -x "$PY" ] || ! "$PY" -c 'import sys' >/dev/null 2>&1; then
    log "creating venv at $VENV"
    rm -rf "$VENV"
    python3 -m venv "$VENV"
fi

pip_pkgs=()
"$PY" -c 'import pxr.Usd' >/dev/null 2>&1 || pip_pkgs+=("$USD_CORE_SPEC")
"$PY" -c 'import OpenImageIO' >/dev/null 2>&1 || pip_pkgs+=("$OIIO_SPEC")
"$PY" -c 'import OpenEXR' >/dev/null 2>&1 || pip_pkgs+=("$OPENEXR_SPEC")
if [ "${#pip_pkgs[@]}" -gt 0 ]; then
    log "pip installing: ${pip_pkgs[*]}"
    "$PY" -m pip install --quiet --disable-pip-version-check "${pip_pkgs[@]}"
else
    log "Python packages already installed"
fi

# ---- Blender (bpy) -------------------------------------------------------------
if [ "${COMB_SKIP_BLENDER:-0}" = "1" ]; then
    log "COMB_SKIP_BLENDER=1: not installing Blender (bpy); its tests will be skipped"
else
    BPY="$BLENDER_VENV/bin/python"
    if [ ! -x "$BPY" ] || ! "$BPY" -c 'import sys' >/dev/null 2>&1; then
        log "creating venv at $BLENDER_VENV"
        rm -rf "$BLENDER_VENV"
        python3 -m venv "$BLENDER_VENV"
    fi
    if ! "$BPY" -c 'import bpy' >/dev/null 2>&1; then
        log "pip installing: $BPY_SPEC (about 374 MB)"
        "$BPY" -m pip install --quiet --disable-pip-version-check "$BPY_SPEC"
    else
        log "Blender (bpy) already installed"
    fi
    "$BPY" -c 'import bpy; print(f"Blender {bpy.app.version_string} (bpy) at {bpy.__file__}")' 2>/dev/null | tail -1
fi

# ---- Verify and report -------------------------------------------------------
"$PY" - <<'EOF'
import sys
from pxr import Usd
import OpenImageIO as oiio
import OpenEXR
try:
    from importlib.metadata import version
    usd_pkg = version("usd-core")
except Exception:
    usd_pkg = "?"
print(f"usd-core {usd_pkg} (pxr Usd {'.'.join(map(str, Usd.GetVersion()))})")
print(f"OpenImageIO {oiio.__version__}, OpenEXR (Python) {OpenEXR.__version__ if hasattr(OpenEXR, '__version__') else '?'}")
print(f"python {sys.version.split()[0]} at {sys.executable}")
EOF
vk="$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)"
if command -v vulkaninfo >/dev/null 2>&1 && command -v xvfb-run >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1; then
    echo "setup ok: mesa-vulkan-drivers $vk, vulkaninfo, xvfb-run, xdotool, venv $VENV"
else
    echo "setup FAILED: vulkaninfo, xvfb-run or xdotool not on PATH" >&2
    exit 1
fi
