#!/usr/bin/env bash
# Checks that recordings written with Rerun 0.36.3 open in a NEWER Rerun viewer:
#   scripts/viewer-newer-check.sh RECORDINGS_DIR [VERSION [OUT_DIR]]
# VERSION is a rerun-sdk release on PyPI (default: the newest one, from `pip index versions`).
# OUT_DIR defaults to target/viewer-newer/VERSION. See docs/VIEWERS.md.
#
# For every RECORDINGS_DIR/*.rrd it
#   1. installs that viewer in its own venv (VENV, default ~/.cache/kneesim/rerun-VERSION), and
#      Mesa's software Vulkan driver where it is missing;
#   2. runs `rerun rrd verify` on the original file;
#   3. copies the file to OUT_DIR/migrated/ and runs `rerun rrd migrate` on the copy (the original
#      is never touched: migrate rewrites in place and leaves NAME.backup.rrd), then verifies it;
#   4. reads every Scalars value of the original and of the migrated copy with that SDK's Python
#      reader and fails unless both hold the same, non-zero number of scalars;
#   5. opens the original in the viewer, headless, waits until it has loaded, pauses the time
#      cursor where 0.36.3's `--screenshot-to` lands (0.916667 s on `time`) and saves
#      OUT_DIR/NAME.png, failing on a blank image, on a view that reports an error or on an image
#      that still changes once paused (data still arriving).
# Step 5 does not use `--screenshot-to`: from 0.38 on the viewer loads a file through its "Viewer
# catalog" and streams the chunks in, so that screenshot is taken before the plots have data
# (and still passes viewer-check.sh's blank-image test). It drives the viewer through its Python
# API (`rerun.experimental.ViewerClient`) instead; for 0.36/0.37 it uses `--screenshot-to`.
set -euo pipefail

if [ $# -lt 1 ]; then
    sed -n '2,5p' "$0" >&2
    exit 2
fi
REC_DIR=$1
VERSION=${2:-}
PYTHON=${PYTHON:-python3}

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

if [ -z "$VERSION" ]; then
    VERSION=$("$PYTHON" -m pip index versions rerun-sdk 2>/dev/null | sed -n 's/^rerun-sdk (\(.*\))$/\1/p')
    [ -n "$VERSION" ] || { echo "could not ask PyPI for the newest rerun-sdk; pass VERSION" >&2; exit 1; }
    echo "newest rerun-sdk on PyPI: $VERSION"
fi
OUT_DIR=${3:-target/viewer-newer/$VERSION}
VENV=${VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/kneesim/rerun-$VERSION}

installed=$("$VENV/bin/rerun" --version 2>/dev/null || true)
if [[ "$installed" != "rerun-cli $VERSION "* ]]; then
    echo "installing rerun-sdk==$VERSION into $VENV"
    "$PYTHON" -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check "rerun-sdk==$VERSION" pillow
fi
RERUN="$VENV/bin/rerun"
PY="$VENV/bin/python"
if ! ls /usr/share/vulkan/icd.d/lvp_icd.*.json >/dev/null 2>&1; then
    echo "installing Mesa's Vulkan driver (apt-get install mesa-vulkan-drivers)"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi
installed=$("$RERUN" --version)
echo "${installed%%$'\n'*}"

shopt -s nullglob
files=("$REC_DIR"/*.rrd)
if [ ${#files[@]} -eq 0 ]; then
    echo "no .rrd files in $REC_DIR: run \`cargo run --release -- record --out-dir $REC_DIR\` first" >&2
    exit 1
fi
mkdir -p "$OUT_DIR/migrated"

for rrd in "${files[@]}"; do
    name=$(basename "$rrd" .rrd)
    case "$name" in *.backup) continue ;; esac
    echo "== $rrd"
    "$RERUN" rrd verify "$rrd"

    mig="$OUT_DIR/migrated/$name.rrd"
    rm -f "$mig" "$OUT_DIR/migrated/$name.backup.rrd"
    cp "$rrd" "$mig"
    chmod u+w "$mig"
    "$RERUN" rrd migrate "$mig"
    "$RERUN" rrd verify "$mig"

    # Every Scalars value, through the SDK's reader (rerun.chunk from 0.38 on, rerun.experimental before).
    "$PY" - "$rrd" "$mig" <<'PY'
import sys
try:
    from rerun.chunk import RrdReader
    reader = "rerun.chunk.RrdReader"
except ImportError:
    from rerun.experimental import RrdReader
    reader = "rerun.experimental.RrdReader"

def scalars(path):
    n = 0
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        if "Scalars:scalars" in batch.schema.names and not chunk.is_static:
            n += sum(1 for v in batch.column(batch.schema.names.index("Scalars:scalars")).to_pylist() if v)
    return n

orig, mig = scalars(sys.argv[1]), scalars(sys.argv[2])
print(f"{sys.argv[1]}: {orig} scalars read with {reader}; migrated copy: {mig}")
if orig == 0 or orig != mig:
    sys.exit(f"{sys.argv[1]}: scalars differ or missing ({orig} vs {mig})")
PY

    # Screenshot of the original, once the viewer has loaded it.
    RUST_LOG=error timeout 180 "$PY" - "$rrd" "$OUT_DIR/$name.png" <<'PY' >"$OUT_DIR/$name.log" 2>&1 \
        || { echo "viewer failed on $rrd:" >&2; cat "$OUT_DIR/$name.log" >&2; exit 1; }
import hashlib, importlib.metadata, inspect, os, signal, socket, subprocess, sys, time
from rerun.experimental import ViewerClient

signal.signal(signal.SIGTERM, lambda *_: sys.exit("timed out"))  # so that `finally` stops the viewer

rrd, png = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
rerun = os.path.join(os.path.dirname(sys.executable), "rerun")
base = [rerun, "--headless", "--renderer", "vulkan", "--bind", "127.0.0.1", "--window-size", "1600x900"]
client = ViewerClient.__dict__
state_of = "get_state" if "get_state" in client else "viewer_state" if "viewer_state" in client else None
if state_of is None:  # 0.36 / 0.37: no state API, but --screenshot-to waits for the data there
    subprocess.run(base + ["--port", "auto", "--screenshot-to", png, rrd], check=True)
    print("took the screenshot with --screenshot-to")
    sys.exit(0)

with socket.socket() as s:
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
# `rerun` in a venv is a Python wrapper that starts the real binary: give both a process group
# of their own, so that the whole group can be stopped at the end.
viewer = subprocess.Popen(base + ["--port", str(port), rrd], start_new_session=True)

def shot(c):
    if os.path.exists(png):
        os.remove(png)
    c.save_screenshot(png)
    for _ in range(100):
        if os.path.exists(png) and os.path.getsize(png) > 0:
            break
        time.sleep(0.1)
    time.sleep(0.3)
    return hashlib.sha256(open(png, "rb").read()).hexdigest()

try:
    deadline = time.time() + 120
    c, st = None, None
    while time.time() < deadline:
        try:
            c = c or ViewerClient.connect(f"rerun+http://127.0.0.1:{port}/proxy")
            st = getattr(c, state_of)()
            if st.views and st.recordings and all(t.end is not None for r in st.recordings for t in r.timelines) \
                    and not getattr(st, "loading", []):
                break
        except Exception:
            pass
        time.sleep(0.5)
    else:
        sys.exit(f"{rrd}: the viewer did not finish loading in 120 s (last state: {st})")
    rec = next(r for r in st.recordings if r.store_id == st.active_recording)
    timeline = rec.current_timeline
    kind = {t.name: t.time_type for t in rec.timelines}.get(timeline)
    params = inspect.signature(c.set_time).parameters
    pause = {"play_state": "paused"} if "play_state" in params else {}  # 0.38-0.40 pause by default
    if timeline == "time":
        c.set_time("time", duration=0.916667, **pause)
    elif kind == "sequence" and rec.current_time is not None:
        c.set_time(timeline, sequence=rec.current_time, **pause)
    time.sleep(1)
    previous = shot(c)
    for _ in range(30):  # paused: the picture changes only while data still arrives
        time.sleep(1)
        current = shot(c)
        if current == previous:
            break
        previous = current
    else:
        sys.exit(f"{rrd}: the picture kept changing for 30 s")
    st = getattr(c, state_of)()
    bad = [(v.name, r.summary) for v in st.views for r in v.reports if r.severity == "error"]
    if bad:
        sys.exit(f"{rrd}: views report errors: {bad}")
    version = getattr(st, "viewer_version", None) or importlib.metadata.version("rerun-sdk")
    print(f"{len(st.views)} views, timeline {timeline}, viewer {version}")
finally:
    os.killpg(viewer.pid, signal.SIGTERM)
    try:
        viewer.wait(10)
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(viewer.pid, signal.SIGKILL)  # the binary may outlive its wrapper
    except ProcessLookupError:
        pass
PY
    grep -E '^[0-9]+ views|--screenshot-to' "$OUT_DIR/$name.log" || true
    "$PY" "$(dirname "$0")/png_not_blank.py" "$OUT_DIR/$name.png"
done
echo "all recordings in $REC_DIR open in Rerun $VERSION; screenshots in $OUT_DIR"
