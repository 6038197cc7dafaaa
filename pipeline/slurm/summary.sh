#!/bin/bash
# The final job of a nightly submission (pipeline/slurm/submit.sh), run after every task of the
# array ended in any way (afterany): writes OUT/<session>/.job.json for the sessions of this
# submission, then the nightly summary (OUT/index.html, OUT/status.json) over every session of
# the inbox with `hybridmap report --batch`, whose exit code it returns (1: a session failed).
#
#   summary.sh <array job id> <session list> <hybridmap> <inbox> <out> <stages>
#
# Per session, best source first: sacct (when the cluster stores accounting: state, node,
# elapsed, MaxRSS), scontrol (the controller keeps ended jobs for MinJobAge seconds: state,
# node, run time), the task's own record OUT/<session>/.slurm-task (task.sh). A task cancelled
# before it started has only the first two. Peak RSS: sacct's MaxRSS, else the batch step's
# MaxRSS that task.sh read with sstat, else (in hybridmap report) the manifests' peaks.
set -u
[ $# -eq 6 ] || { echo "summary.sh: expected 6 arguments, got $#" >&2; exit 2; }
array=$1 list=$2 hm=$3 inbox=$4 out=$5 stages=$6

# "323788K" / "1.5G" / "512M" (sacct, sstat) -> MiB; empty when not a size.
to_mib() {
  awk -v v="$1" 'BEGIN {
    if (v !~ /^[0-9.]+[KMGT]?$/) exit;
    u = substr(v, length(v)); n = v + 0;
    f = (u == "K") ? 1 / 1024 : (u == "G") ? 1024 : (u == "T") ? 1048576 : \
        (u == "M") ? 1 : 1 / 1048576;
    printf "%.1f", n * f }'
}
# "[D-]HH:MM:SS" or "MM:SS" -> seconds.
to_seconds() {
  awk -v v="$1" 'BEGIN {
    d = 0; if (index(v, "-")) { split(v, a, "-"); d = a[1]; v = a[2] }
    n = split(v, t, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + t[i];
    if (v ~ /^[0-9:]+$/) printf "%d", d * 86400 + s }'
}
# Keeps a value only when it is a plain token (ids, states, node lists): the JSON is printf'd.
token_re='^[][A-Za-z0-9_.,:+-]+$'
token() { if [[ "$1" =~ $token_re ]]; then printf '%s' "$1"; fi; }
field() { sed -n "s/^$1=//p" "$2" 2>/dev/null | head -n 1; }

# sacct works where accounting storage is on; elsewhere it says it is disabled.
sacct_rows=""
fmt=JobID,State,NodeList,ElapsedRaw,MaxRSS
# slurmctld sends a task's end to slurmdbd asynchronously: for a few seconds after the tasks
# ended sacct may still show one running; wait for the database to catch up (at most 30 s).
query_sacct() {
  local rows tries=0
  while rows=$(sacct -n -P -j "$array" --format=$fmt 2>/dev/null) && [ -n "$rows" ]; do
    cut -d '|' -f 1,2 <<<"$rows" | grep -v '^[^|]*\.' | grep -qE '\|(PENDING|RUNNING|COMPLETING)' ||
      break
    tries=$((tries + 1))
    [ "$tries" -lt 30 ] || break
    sleep 1
  done
  printf '%s' "$rows"
}
if sacct_rows=$(query_sacct) && [ -n "$sacct_rows" ]; then
  echo "summary: job figures from sacct"
else
  sacct_rows=""
  echo "summary: sacct has no record of job $array (accounting storage off?): using scontrol" \
    "and the tasks' own records"
fi
scontrol_rows=$(scontrol -o show job "$array" 2>/dev/null || true)

i=0
while IFS= read -r session; do
  [ -n "$session" ] || continue
  id="${array}_$i"
  work=$out/$session
  rec=$work/.slurm-task
  state="" node="" wall="" rss="" rss_source="" source=""
  if [ -f "$rec" ] && [ "$(field array_job_id "$rec")" = "$array" ]; then
    source=job
    state=$(field state "$rec")
    node=$(field node "$rec")
    s0=$(field start "$rec") s1=$(field end "$rec")
    [ -n "$s0" ] && [ -n "$s1" ] && wall=$((s1 - s0))
    rss=$(to_mib "$(field maxrss "$rec")")
    [ -n "$rss" ] && rss_source=sstat
  fi
  line=$(printf '%s\n' "$scontrol_rows" | grep -E "ArrayJobId=$array ArrayTaskId=$i( |$)" |
    head -n 1)
  if [ -n "$line" ]; then
    source=scontrol
    state=$(printf '%s\n' "$line" | sed -n 's/.*JobState=\([^ ]*\).*/\1/p')
    n=$(printf '%s\n' "$line" | sed -n 's/.* NodeList=\([^ ]*\).*/\1/p')
    [ -n "$n" ] && [ "$n" != "(null)" ] && node=$n
    run_time=$(printf '%s\n' "$line" | sed -n 's/.*RunTime=\([^ ]*\).*/\1/p')
    [ -z "$wall" ] && wall=$(to_seconds "$run_time")
  fi
  if [ -n "$sacct_rows" ]; then
    row=$(printf '%s\n' "$sacct_rows" | grep -E "^${id}\|" | head -n 1)
    if [ -n "$row" ]; then
      source=sacct
      IFS='|' read -r _ state n wall _ <<<"$row"
      state=${state%% *}  # "CANCELLED by 0" -> CANCELLED
      [ -n "$n" ] && [ "$n" != "None" ] && node=$n
      # MaxRSS is a step's: the largest among the task's steps.
      best=""
      while IFS='|' read -r sid _ _ _ r; do
        case "$sid" in "$id".*) ;; *) continue ;; esac
        m=$(to_mib "$r")
        [ -n "$m" ] || continue
        if [ -z "$best" ] || awk -v a="$m" -v b="$best" 'BEGIN { exit !(a > b) }'; then best=$m; fi
      done <<<"$sacct_rows"
      [ -n "$best" ] && rss=$best && rss_source=sacct
    fi
  fi
  [ -n "$state" ] || state=UNKNOWN
  {
    printf '{"job_id": "%s", "state": "%s", "node": "%s", "source": "%s"' \
      "$(token "$id")" "$(token "$state")" "$(token "$node")" "$source"
    [ -n "$wall" ] && printf ', "wall_s": %s' "$wall"
    [ -n "$rss" ] && printf ', "peak_rss_mb": %s, "rss_source": "%s"' "$rss" "$rss_source"
    printf '}\n'
  } >"$work/.job.json.tmp" && mv "$work/.job.json.tmp" "$work/.job.json"
  echo "summary: $session: job $id $state on ${node:--} (${wall:--} s, ${rss:--} MiB;" \
    "from ${source:-nothing})"
  i=$((i + 1))
done <"$list"

works=()
for d in "$inbox"/*/; do
  [ -d "$d" ] || continue
  works+=("$out/$(basename "$d")")
done
exec "$hm" report --batch --out "$out" --stages "$stages" "${works[@]}"
