#!/usr/bin/env bash
# A kneesim sweep as a Slurm job array, one shard per array task, and the merge of the shards
# as a job that depends on the array (the README's "Sweeps and sharding" recipe as a file to
# adapt; scripts/slurm-sweep-check.sh runs exactly this file on a local test cluster).
#
#   scripts/slurm-job-array.sh submit [--wait]
#       submits the array (--array=1-$SHARDS) and the merge job
#       (--dependency=afterok:ARRAY_JOB_ID --kill-on-invalid-dep=yes) and prints both job ids.
#       With --wait it waits (sbatch --wait on the merge job, which ends once the whole array
#       has), then checks that every array task and the merge ended COMPLETED with exit code 0,
#       prints their states, and fails (showing the failed jobs' output) otherwise.
#   sbatch scripts/slurm-job-array.sh
#       the array alone, with the #SBATCH lines below (8 tasks); merge afterwards with
#   scripts/slurm-job-array.sh merge          (SHARDS=N ... for an array of N tasks, not 8)
#       cat the CSVs in shard order into $OUT_DIR/$NAME.csv, `rerun rrd merge` the .rrd files
#       into $OUT_DIR/$NAME.rrd and `rerun rrd verify` the result.
# Job output goes to kneesim-sweep-ARRAYID_TASK.out and NAME-merge-JOBID.out in the directory
# sbatch was called from, which is also where a relative OUT_DIR is.
# Inside an array task (SLURM_ARRAY_TASK_ID is set) it runs shard
# $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; the array must be 1-N.
#
# Environment (defaults in brackets; sbatch passes the submitter's environment to the jobs):
#   KNEESIM     the kneesim binary [kneesim]          RERUN   the rerun CLI [rerun]
#   SWEEP_ARGS  the grid [--vary eta=0:2:0.01 --vary leg.lower_leg_mass_kg=2:3.2:0.1]
#   CURVES      --curves auto|always|never [auto]     SHARDS  number of array tasks [8]
#   NAME        sweep name [design]                    OUT_DIR output directory [results]
# Any sbatch option also works as usual: SBATCH_PARTITION, SBATCH_OUTPUT, ... or the lines below.
# Installs nothing and starts no process of its own outside the jobs it submits.
#SBATCH --job-name=kneesim-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

KNEESIM=${KNEESIM:-kneesim}
RERUN=${RERUN:-rerun}
SWEEP_ARGS=${SWEEP_ARGS:---vary eta=0:2:0.01 --vary leg.lower_leg_mass_kg=2:3.2:0.1}
CURVES=${CURVES:-auto}
NAME=${NAME:-design}
OUT_DIR=${OUT_DIR:-results}

fail() {
    echo "slurm-job-array.sh: $*" >&2
    exit 1
}

run_shard() {
    local i=$SLURM_ARRAY_TASK_ID n=${SLURM_ARRAY_TASK_COUNT:?not set: is this an array job?}
    if [ "${SLURM_ARRAY_TASK_MIN:-}" != 1 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != "$n" ]; then
        fail "the array must be 1-N with no step (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}, $n tasks)"
    fi
    if [ -n "${SHARDS:-}" ] && [ "$SHARDS" != "$n" ]; then
        fail "SHARDS=$SHARDS but the array has $n tasks"
    fi
    local args
    read -r -a args <<<"$SWEEP_ARGS"
    mkdir -p "$OUT_DIR"
    echo "shard $i/$n on $(hostname -s): $KNEESIM sweep ${args[*]} --curves $CURVES --shard $i/$n"
    "$KNEESIM" sweep "${args[@]}" --curves "$CURVES" --shard "$i/$n" \
        --name "$NAME" --out-dir "$OUT_DIR" --quiet
}

merge() {
    local n=${SHARDS:-8} i csvs=() rrds=()
    for i in $(seq 1 "$n"); do
        csvs+=("$OUT_DIR/$NAME.shard-$i-of-$n.csv")
        rrds+=("$OUT_DIR/$NAME.shard-$i-of-$n.rrd")
    done
    for i in "${csvs[@]}" "${rrds[@]}"; do
        [ -f "$i" ] || fail "missing $i: did every array task succeed?"
    done
    # In shard order (1, 2, ..., N): only shard 1's CSV has the header.
    cat "${csvs[@]}" >"$OUT_DIR/$NAME.csv.tmp"
    mv "$OUT_DIR/$NAME.csv.tmp" "$OUT_DIR/$NAME.csv"
    "$RERUN" rrd merge "${rrds[@]}" >"$OUT_DIR/$NAME.rrd.tmp"
    mv "$OUT_DIR/$NAME.rrd.tmp" "$OUT_DIR/$NAME.rrd"
    "$RERUN" rrd verify "$OUT_DIR/$NAME.rrd"
    echo "merged $n shards into $OUT_DIR/$NAME.csv ($(($(wc -l <"$OUT_DIR/$NAME.csv") - 1)) runs) and $OUT_DIR/$NAME.rrd"
}

# "JOBID TASK STATE EXITCODE" for every job in the given jobs (array tasks one line each).
job_states() {
    local id
    for id in "$@"; do
        scontrol show job -o "$id" 2>/dev/null | awk '{
            id = ""; task = "-"; state = ""; code = ""; out = ""
            for (i = 1; i <= NF; i++) {
                split($i, kv, "=")
                if (kv[1] == "JobId") id = kv[2]
                else if (kv[1] == "ArrayTaskId") task = kv[2]
                else if (kv[1] == "JobState") state = kv[2]
                else if (kv[1] == "ExitCode") code = kv[2]
                else if (kv[1] == "StdOut") out = substr($i, 8)
            }
            print id, task, state, code, out
        }' | grep . || echo "$id - UNKNOWN -"
    done
}

submit() {
    local wait=0
    [ "${1:-}" = --wait ] && wait=1
    local self shards=${SHARDS:-8}
    self=$(realpath "$0")
    export SHARDS=$shards KNEESIM RERUN SWEEP_ARGS CURVES NAME OUT_DIR
    local array_id merge_id
    array_id=$(sbatch --parsable --array="1-$shards" "$self")
    array_id=${array_id%%;*}
    # (SBATCH_ARRAY_INX in the environment would make the merge an array too.)
    local merge_opts=(--parsable --job-name="$NAME-merge" --output="%x-%j.out"
        --dependency="afterok:$array_id" --kill-on-invalid-dep=yes)
    echo "submitted array job $array_id (tasks 1-$shards) for $NAME" >&2
    if [ "$wait" = 0 ]; then
        merge_id=$(env -u SBATCH_ARRAY_INX sbatch "${merge_opts[@]}" --wrap "bash $(printf %q "$self") merge")
        echo "submitted merge job ${merge_id%%;*} (after array job $array_id)" >&2
        echo "$array_id ${merge_id%%;*}"
        return
    fi
    # sbatch --wait prints the id when the job is queued and returns when it has ended. A job
    # cancelled because its dependency failed counts as exit 0 for sbatch, hence the check below.
    merge_id=$(env -u SBATCH_ARRAY_INX sbatch "${merge_opts[@]}" --wait --wrap "bash $(printf %q "$self") merge") || true
    merge_id=${merge_id%%;*}
    merge_id=${merge_id%%$'\n'*}
    [ -n "$merge_id" ] || fail "could not submit the merge job"
    # The merge is cancelled as soon as one task fails: let the other tasks end first.
    while [ -n "$(squeue -h -j "$array_id" 2>/dev/null || true)" ]; do sleep 1; done
    # afterok: the merge ran only if every task succeeded. The task states say which did not
    # (a record missing after MinJobAge on a busy cluster shows as UNKNOWN and is no failure).
    local failed=0 merged="" id task state code out
    while read -r id task state code out; do
        echo "job $id task $task: $state exit $code" >&2
        if [ "$id" = "$merge_id" ]; then
            merged="$state $code"
        elif [ "$state" != UNKNOWN ] && { [ "$state" != COMPLETED ] || [ "$code" != 0:0 ]; }; then
            failed=$((failed + 1))
            if [ -f "$out" ]; then
                echo "----- $out (last 30 lines) -----" >&2
                tail -n 30 "$out" >&2
            fi
        fi
    done < <(job_states "$array_id" | sort -k2,2n; job_states "$merge_id")
    if [ "$merged" != "COMPLETED 0:0" ]; then
        local merge_out
        merge_out=$(job_states "$merge_id" | awk '{ print $5 }')
        if [ -f "$merge_out" ]; then
            echo "----- $merge_out -----" >&2
            cat "$merge_out" >&2
        fi
        fail "the merge job $merge_id ended ${merged:-UNKNOWN} ($failed failed array tasks of job $array_id)"
    fi
    echo "$array_id $merge_id"
}

case ${1:-} in
    submit) shift; submit "$@" ;;
    merge) merge ;;
    "")
        [ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not in an array task: use 'submit', 'merge' or sbatch this file"
        run_shard
        ;;
    *) fail "unknown command $1 (submit [--wait], merge, or none inside an array task)" ;;
esac
