#!/usr/bin/env bash
# Opens every recording in the real Rerun viewer, headless, and saves a screenshot of each:
#   scripts/viewer-check.sh [RECORDINGS_DIR [SCREENSHOT_DIR]]
# Installs the matching viewer (rerun-sdk 0.36.3 from PyPI) and Mesa's software Vulkan driver
# where they are missing. Fails unless every file passes `rerun rrd verify`, the viewer exits 0
# and the screenshot is not blank.
set -euo pipefail

REC_DIR=${1:-recordings}
OUT_DIR=${2:-target/screenshots}
RERUN_VERSION=0.36.3

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

installed=$(rerun --version 2>/dev/null || true)
if [[ "$installed" != *"rerun-cli $RERUN_VERSION "* ]]; then
    echo "installing the Rerun viewer $RERUN_VERSION (pip install rerun-sdk==$RERUN_VERSION)"
    python3 -m pip install --quiet --disable-pip-version-check "rerun-sdk==$RERUN_VERSION"
    hash -r
fi
if ! ls /usr/share/vulkan/icd.d/lvp_icd.*.json >/dev/null 2>&1; then
    echo "installing Mesa's Vulkan driver (apt-get install mesa-vulkan-drivers)"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi

mkdir -p "$OUT_DIR"
shopt -s nullglob
files=("$REC_DIR"/*.rrd)
if [ ${#files[@]} -eq 0 ]; then
    echo "no .rrd files in $REC_DIR: run \`cargo run --release -- record --out-dir $REC_DIR\` first" >&2
    exit 1
fi
for rrd in "${files[@]}"; do
    name=$(basename "$rrd" .rrd)
    rerun rrd verify "$rrd"
    # RUST_LOG=error keeps the viewer's start-up notifications out of the picture.
    RUST_LOG=error timeout 180 rerun --headless --renderer vulkan --bind 127.0.0.1 --port auto \
        --window-size 1600x900 --screenshot-to "$OUT_DIR/$name.png" "$rrd" >"$OUT_DIR/$name.log" 2>&1 \
        || { echo "viewer failed on $rrd:" >&2; cat "$OUT_DIR/$name.log" >&2; exit 1; }
    python3 "$(dirname "$0")/png_not_blank.py" "$OUT_DIR/$name.png"
done
