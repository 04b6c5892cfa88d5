#!/usr/bin/env bash
# CTest slurm.bench: `explore bench --backend slurm` through a real single-node Slurm
# (local-cluster.sh), against the local backend on the same runs.
#   test_bench_slurm.sh EXPLORE WORKDIR
# 1. the local backend writes the reference table;
# 2. Slurm runs the same bench, one task is cancelled while it runs: the failure is
#    reported with its logs, the others go on, the table says 1 of 2 for that cell;
# 3. a rerun with --no-wait submits only the cancelled run and returns;
# 4. a rerun collects it: the table equals the local one (all but the wall-clock
#    window duration) and the complete runs were not redone.
# Exits 77 (CTest's SKIP_RETURN_CODE) when not root. The cluster is stopped on any exit.
set -euo pipefail

EXPLORE=${1:?usage: $0 EXPLORE WORKDIR}
WORK=${2:?usage: $0 EXPLORE WORKDIR}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: slurm.bench needs root (it installs and starts a Slurm cluster on this machine)"
  exit 77
fi

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
contains() {  # FILE TEXT
  grep -qF -- "$2" "$1" || { cat "$1" >&2; fail "$1 does not say '$2'"; }
}
# table.csv without the wall-clock window duration (mean and std, columns 14-15).
deterministic() { cut -d, -f1-13,16 "$1"; }

rm -rf "$WORK"
mkdir -p "$WORK"
CLUSTER=$(mktemp -d /tmp/explore-slurm.XXXXXX)
trap '"$HERE/local-cluster.sh" stop "$CLUSTER" || true' EXIT
"$HERE/local-cluster.sh" start "$CLUSTER" > /dev/null
export SLURM_CONF=$CLUSTER/slurm.conf

# 300 s of sim time: a run lasts several seconds of wall time after it starts writing,
# so the cancel below lands while it runs (with 60 s it once landed as the run ended,
# which then counted as done).
BENCH=(bench --worlds corridor --detectors "ada,dsvp" --seeds 2 --duration 300)
LOCAL=$WORK/local
SLURM=$WORK/slurm
SLURM_ARGS=(--backend slurm --array-limit 2 --out "$SLURM")

t0=$(date +%s)
"$EXPLORE" "${BENCH[@]}" --jobs 2 --out "$LOCAL" > "$WORK/local.out" 2>&1 || { cat "$WORK/local.out"; fail "local bench"; }
t1=$(date +%s)
echo "local backend: 4 runs in $((t1 - t0)) s"

# A partition the cluster does not have: sbatch's refusal is one line, exit 1.
if "$EXPLORE" "${BENCH[@]}" "${SLURM_ARGS[@]}" --partition no-such-partition --no-plots > "$WORK/bad.out" 2>&1; then
  fail "an unknown partition was accepted"
fi
contains "$WORK/bad.out" "explore: error: bench: sbatch failed"
[ ! -e "$SLURM/slurm/jobs.txt" ] || fail "a refused submission was recorded"

# 2. Slurm, waiting; the task of corridor-ada-seed2 (array index 1) is cancelled as it
# runs: once Slurm says it runs and its run has started writing metrics.csv.
"$EXPLORE" "${BENCH[@]}" "${SLURM_ARGS[@]}" --no-plots > "$WORK/slurm1.out" 2>&1 &
bench_pid=$!
job=""
for _ in $(seq 1 1200); do
  [ -z "$job" ] && [ -s "$SLURM/slurm/jobs.txt" ] && job=$(cut -d' ' -f1 "$SLURM/slurm/jobs.txt")
  if [ -n "$job" ] && [ -s "$SLURM/runs/corridor-ada-seed2/metrics.csv" ] &&
    [ "$(squeue -h -j "${job}_1" -o %T 2>/dev/null)" = RUNNING ]; then
    scancel "${job}_1"
    break
  fi
  sleep 0.1
done
rc=0
wait "$bench_pid" || rc=$?
t2=$(date +%s)
cat "$WORK/slurm1.out"
[ -n "$job" ] || fail "no job was submitted"
[ "$rc" -eq 1 ] || fail "the bench with a cancelled task exited $rc, not 1"
contains "$WORK/slurm1.out" "corridor-ada-seed2 FAILED (CANCELLED"
contains "$WORK/slurm1.out" "(log $SLURM/logs/corridor-ada-seed2.log; Slurm's log $SLURM/logs/slurm-${job}_1.log)"
contains "$WORK/slurm1.out" "Slurm job $job: 0 pending, 0 running, 3 done, 1 failed"
contains "$SLURM/table.md" "3 of 4 runs complete"
contains "$SLURM/table.md" "| corridor | ada | 1 of 2 |"
contains "$SLURM/table.md" "| corridor | dsvp | 2 |"
echo "slurm backend: 4 tasks (one cancelled) in $((t2 - t1)) s"
stamp=$(stat -c %y "$SLURM/runs/corridor-ada-seed1/summary.json")

# 3. --no-wait: only the cancelled run is submitted again.
"$EXPLORE" "${BENCH[@]}" "${SLURM_ARGS[@]}" --no-wait > "$WORK/slurm2.out" 2>&1 || { cat "$WORK/slurm2.out"; fail "--no-wait"; }
cat "$WORK/slurm2.out"
contains "$WORK/slurm2.out" "4 runs, 3 already complete, 1 to run on Slurm"
contains "$WORK/slurm2.out" "submitted 1 run as Slurm job"
grep -q "explore bench" "$SLURM/table.md"
contains "$SLURM/table.md" "| corridor | ada | 1 of 2 |"  # not rewritten before collection

# 4. The same command without --no-wait collects, writes the tables and the curves.
"$EXPLORE" "${BENCH[@]}" "${SLURM_ARGS[@]}" > "$WORK/slurm3.out" 2>&1 || { cat "$WORK/slurm3.out"; fail "collecting"; }
t3=$(date +%s)
cat "$WORK/slurm3.out"
contains "$WORK/slurm3.out" "[1/1] corridor-ada-seed2 done"
contains "$SLURM/table.md" "4 of 4 runs complete"
[ "$(stat -c %y "$SLURM/runs/corridor-ada-seed1/summary.json")" = "$stamp" ] || fail "a complete run was redone"
if grep -q "bench: curves in" "$WORK/local.out"; then
  [ -f "$SLURM/plots/corridor_fig4.png" ] || fail "no curves from the Slurm bench"
fi
if ! diff <(deterministic "$LOCAL/table.csv") <(deterministic "$SLURM/table.csv"); then
  fail "the Slurm table differs from the local one"
fi
echo "slurm backend: resubmission collected in $((t3 - t2)) s; the table equals the local backend's"
