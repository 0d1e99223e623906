#!/usr/bin/env bash
# CI check of the Slurm recipe: a sharded sweep run as a job array on a throw-away single-node
# cluster gives the same results as the same sweep run in one piece.
#
#   scripts/slurm-sweep-check.sh KNEESIM_BINARY [WORK_DIR]
#
# 1. brings up a local Slurm with scripts/slurm-local.sh (in WORK_DIR/slurm) and runs
#    `scripts/slurm-job-array.sh submit --wait` in it: a job array of $SHARDS tasks (one
#    `kneesim sweep ... --shard I/N` each) and the merge as a job depending on it
#    (afterok); the cluster is always stopped again, also on failure and Ctrl-C;
# 2. runs the same sweep unsharded;
# 3. checks that the merged CSV is byte-identical to the unsharded one (cmp), that the merged
#    recording passes `rerun rrd verify`, and, reading both recordings with Rerun's Python
#    reader (scripts/compare_recordings.py), that they hold the same values: every
#    (entity, timeline index) -> value of the non-static Scalars (and every other temporal
#    component), the static `parameters` TextDocument and the other static components.
# Prints what it compared and how long each step took; exits non-zero on any difference, on a
# failed job and when a daemon of the test cluster is still running afterwards.
#
# WORK_DIR (default: a new directory under /tmp) holds sharded/, unsharded/, the jobs' output
# (*.out) and slurm/ (config, logs, state of the test cluster); it is kept for inspection.
# Environment: SHARDS [4], SWEEP_ARGS [a 36-run grid], CURVES [auto: per-run curves since the
# grid has at most 100 runs].
# Installs: Debian's slurm-wlm and munge (apt-get, through slurm-local.sh) when missing, and
# rerun-sdk==0.36.3 from PyPI (pip) when `rerun --version` does not report 0.36.3.
# Must run as root (the Slurm daemons do).
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd -P)
KNEESIM=$(realpath "$1")
[ -x "$KNEESIM" ] || { echo "slurm-sweep-check.sh: $1 is not an executable" >&2; exit 2; }
if [ $# -eq 2 ]; then
    WORK=$2
    mkdir -p "$WORK"
else
    WORK=$(mktemp -d /tmp/kneesim-slurm.XXXXXX)
    chmod 0755 "$WORK" # munged wants its socket's directories searchable by all
fi
WORK=$(cd "$WORK" && pwd -P)
RERUN_VERSION=0.36.3
export SHARDS=${SHARDS:-4}
export SWEEP_ARGS=${SWEEP_ARGS:---vary eta=0:2:0.4 --vary leg.j_o_kg_m2=0,0.02,0.05 --vary leg.lower_leg_mass_kg=2.5,3}
export CURVES=${CURVES:-auto}
export NAME=sweep

START=$SECONDS
# slurm-local.sh stops the cluster on Ctrl-C by itself; this only makes the exit status say so.
trap 'echo "slurm-sweep-check.sh: interrupted" >&2; exit 130' INT TERM
step() { echo "== [$((SECONDS - START)) s] $*"; }
fail() {
    echo "slurm-sweep-check.sh: FAILED: $*" >&2
    exit 1
}

step "kneesim: $KNEESIM; work dir: $WORK; $SHARDS shards of: $SWEEP_ARGS --curves $CURVES"

installed=$(rerun --version 2>/dev/null || true)
if [[ "$installed" != *"rerun-cli $RERUN_VERSION "* ]]; then
    step "installing the Rerun CLI and Python reader $RERUN_VERSION (pip install rerun-sdk==$RERUN_VERSION)"
    python3 -m pip install --quiet --disable-pip-version-check "rerun-sdk==$RERUN_VERSION"
    hash -r
fi
RERUN=$(command -v rerun)
export RERUN KNEESIM

rm -rf "$WORK/sharded" "$WORK/unsharded" "$WORK"/*.out
step "sharded sweep on a local Slurm cluster (scripts/slurm-job-array.sh submit --wait)"
(cd "$WORK" && OUT_DIR="$WORK/sharded" \
    "$HERE/slurm-local.sh" run "$WORK/slurm" -- "$HERE/slurm-job-array.sh" submit --wait) \
    || fail "the sharded sweep on Slurm failed (job output: $WORK/*.out, daemon logs: $WORK/slurm/log/)"
# slurm-local.sh stops what it started; make sure (our daemons have $WORK/slurm/ in their
# command line, no other process has).
if leftover=$(pgrep -a -f "$WORK/slurm/"); then
    fail "processes of the test cluster are still running: $leftover"
fi
for i in $(seq 1 "$SHARDS"); do
    cat "$WORK/kneesim-sweep-"*"_$i.out"
done | sed 's/^/    /'

step "unsharded sweep"
read -r -a sweep_args <<<"$SWEEP_ARGS"
"$KNEESIM" sweep "${sweep_args[@]}" --curves "$CURVES" --name "$NAME" --out-dir "$WORK/unsharded" --quiet

failures=()
merged_csv=$WORK/sharded/$NAME.csv
whole_csv=$WORK/unsharded/$NAME.csv
step "CSV: cmp $merged_csv $whole_csv"
if cmp "$merged_csv" "$whole_csv"; then
    echo "    identical: $(wc -l <"$whole_csv") lines ($(($(wc -l <"$whole_csv") - 1)) runs), $(wc -c <"$whole_csv") bytes"
else
    diff "$merged_csv" "$whole_csv" | head -n 8 | cut -c1-200 || true
    failures+=("the merged CSV differs from the unsharded one")
fi

step "rerun rrd verify $WORK/sharded/$NAME.rrd"
"$RERUN" rrd verify "$WORK/sharded/$NAME.rrd" || failures+=("the merged recording does not verify")

step "recordings: scripts/compare_recordings.py"
# Every shard carries the same `parameters` text, so the merged file must match byte for byte.
python3 "$HERE/compare_recordings.py" "$WORK/sharded/$NAME.rrd" "$WORK/unsharded/$NAME.rrd" \
    || failures+=("the merged recording differs from the unsharded one")

if [ ${#failures[@]} -gt 0 ]; then
    fail "$(printf '%s; ' "${failures[@]}")(total $((SECONDS - START)) s)"
fi
step "passed: the $SHARDS-shard Slurm sweep equals the unsharded one (total $((SECONDS - START)) s)"
