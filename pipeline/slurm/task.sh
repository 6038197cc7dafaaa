#!/bin/bash
# One task of the nightly job array (pipeline/slurm/submit.sh): the Make chain of one session.
#
#   task.sh <session list> <hybridmap> <session.mk> <inbox> <out> <stages> <config> <set>
#
# Task i (SLURM_ARRAY_TASK_ID) takes line i+1 of the list. Like the local nightly
# (pipeline/nightly.mk) the chain's output goes to OUT/<session>/.chain.log and its exit code
# to OUT/<session>/.chain.rc. The job's own record goes to OUT/<session>/.slurm-task: job id,
# node, start and end, exit code, and the batch step's MaxRSS from sstat (jobacct_gather
# samples it even when accounting storage is off); the summary job (summary.sh) merges it with
# what sacct or scontrol know.
#
# Cancelled (scancel, time limit, node shutdown), Slurm sends SIGTERM to every process of the
# job: the stage dies before its manifest is renamed into place, and make deletes the target
# of any recipe it was running (a manifest written just before the signal included), so
# nothing of the interrupted stage is taken as done; this script waits for make, records the
# cancellation and deletes the stages' temporary files (formats/atomic_file.h names them
# <file>.tmp-<pid>-<n>), then exits 143.
set -u
[ $# -eq 8 ] || { echo "task.sh: expected 8 arguments, got $#" >&2; exit 2; }
list=$1 hm=$2 session_mk=$3 inbox=$4 out=$5 stages=$6 config=$7 set_args=$8
: "${SLURM_ARRAY_TASK_ID:?task.sh runs as a task of a Slurm job array}"
session=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" "$list")
[ -n "$session" ] || { echo "task.sh: no line $((SLURM_ARRAY_TASK_ID + 1)) in $list" >&2; exit 2; }
work=$out/$session
mkdir -p "$work"
echo "nightly: session $session (job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}, id" \
  "$SLURM_JOB_ID) on ${SLURMD_NODENAME:-?}, $(date -u +%Y-%m-%dT%H:%M:%SZ)"

# Two jobs must not run the same session's chain at once (a second submission while the first
# is still queued or running): the second one fails at once, saying so.
exec 9>"$work/.lock"
if ! flock -n 9; then
  echo "nightly: session $session is being processed by another job (lock $work/.lock held)" >&2
  exit 1
fi

delete_temp_files() {
  find "$work" -name '*.tmp-[0-9]*-[0-9]*' -type f -delete 2>/dev/null || true
}

start=$(date +%s)
record() {  # record <state> <exit code>
  local rss
  rss=$(sstat -n -P -j "$SLURM_JOB_ID.batch" --format=MaxRSS 2>/dev/null | head -n 1)
  {
    echo "job_id=${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
    echo "raw_job_id=$SLURM_JOB_ID"
    echo "array_job_id=$SLURM_ARRAY_JOB_ID"
    echo "node=${SLURMD_NODENAME:-}"
    echo "state=$1"
    echo "exit_code=$2"
    echo "start=$start"
    echo "end=$(date +%s)"
    echo "maxrss=$rss"
  } >"$work/.slurm-task.tmp" && mv "$work/.slurm-task.tmp" "$work/.slurm-task"
}

rm -f "$work/.chain.rc" "$work/.job.json"
delete_temp_files  # left by an earlier job killed with SIGKILL
record RUNNING ""

cancelled=0
# shellcheck disable=SC2317  # invoked by the trap
on_term() {
  cancelled=1
  if [ -n "${make_pid:-}" ]; then kill -TERM "$make_pid" 2>/dev/null; fi
}
trap on_term TERM INT

# One thread per CPU the job was given: without a cpuset (task/none) OpenMP would use all of
# the node's cores.
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES  # the chain's make is a top-level one
vars=(HM="$hm" SESSION="$inbox/$session" WORK="$work" SET="$set_args")
[ -n "$stages" ] && vars+=(STAGES="$stages")
[ -n "$config" ] && vars+=(CONFIG="$config")
make --no-print-directory -f "$session_mk" run -j"${SLURM_CPUS_PER_TASK:-1}" "${vars[@]}" \
  >"$work/.chain.log" 2>&1 &
make_pid=$!
# wait returns early when a trapped signal arrives; wait again until make has really exited.
while :; do
  wait "$make_pid"
  rc=$?
  kill -0 "$make_pid" 2>/dev/null || break
done
if [ "$cancelled" -eq 1 ]; then
  delete_temp_files
  echo 143 >"$work/.chain.rc"
  record CANCELLED 143
  echo "nightly: session $session CANCELLED (signal); make removed the interrupted stage's" \
    "target (see $work/.chain.log)" >&2
  exit 143
fi
echo "$rc" >"$work/.chain.rc"
if [ "$rc" -eq 0 ]; then
  record COMPLETED 0
  echo "nightly: session $session ok"
else
  record FAILED "$rc"
  echo "nightly: session $session FAILED (exit $rc; see $work/.chain.log)" >&2
fi
exit "$rc"
