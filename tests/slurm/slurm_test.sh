#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine (Debian's slurm-wlm and munge: munged,
# slurmctld -D, slurmd -D, a generated slurm.conf naming `hostname -s` as controller and
# compute node, all traffic on 127.0.0.1), submits a small sweep as an array job plus the
# afterok merge through scripts/slurm/submit, and checks that the merged tables and report
# equal an unsharded sweep's byte for byte.
#
# Usage: tests/slurm/slurm_test.sh [path/to/sightline]
# Needs root (slurmd runs jobs as their submitter, munged and slurmctld as root here).
# Exits 77 (skipped) when Slurm or munge is not installed or not root, unless
# SIGHTLINE_REQUIRE_SLURM=1, when that is a failure. SIGHTLINE_SLURM_SHARDS (default 3)
# sets the array size.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${1:-$root/build/bin/sightline}"
shards="${SIGHTLINE_SLURM_SHARDS:-3}"
started=$SECONDS

say() { echo "slurm_test: $*" >&2; }
fail() { say "FAIL: $*"; exit 1; }
skip() {
  if [[ "${SIGHTLINE_REQUIRE_SLURM:-0}" == 1 ]]; then fail "$* (SIGHTLINE_REQUIRE_SLURM=1)"; fi
  say "SKIP: $*"; exit 77
}

[[ -x "$bin" ]] || fail "no sightline binary at $bin"
for tool in munged slurmctld slurmd sbatch sinfo squeue scontrol scancel python3 timeout; do
  command -v "$tool" >/dev/null || skip "$tool not installed (scripts/setup installs slurm-wlm and munge)"
done
[[ "$(id -u)" -eq 0 ]] || skip "needs root to run munged, slurmctld and slurmd"

# Nothing from a surrounding Slurm job may leak into ours or into the reference sweep.
while read -r v; do unset "$v"; done < <(compgen -e | grep '^SLURM_' || true)

tmp="$(mktemp -d /tmp/sightline-slurm.XXXXXX)"
pids=()
dump_logs() {
  for f in "$tmp"/*.log "$tmp"/*.console "$tmp"/out/logs/*; do
    [[ -f "$f" ]] || continue
    echo "----- $f (last 30 lines)" >&2
    tail -n 30 "$f" >&2
  done
}
cleanup() {
  local rc=$?
  if ((rc != 0 && rc != 77)); then dump_logs; fi
  if ((rc != 0)) && [[ -n "${array_id:-}" ]]; then
    timeout 10 scancel --quiet "$array_id" "${merge_id:-$array_id}" 2>/dev/null || true
  fi
  # Daemons in reverse start order, by the PIDs we started.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null || true; done
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    for _ in $(seq 50); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${pids[i]}" 2>/dev/null || true
    wait "${pids[i]}" 2>/dev/null || true
  done
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Polls `cmd` every 0.5 s until it succeeds or `seconds` pass.
wait_for() {
  local seconds="$1" what="$2"; shift 2
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    ((SECONDS < deadline)) || fail "timed out after ${seconds}s waiting for $what"
    sleep 0.5
  done
}

# A free TCP port on 127.0.0.1 (nothing accepts a connection on it).
free_port() {
  local p
  for p in $(seq "$1" "$(($1 + 200))"); do
    if ! timeout 1 bash -c "exec 3<>/dev/tcp/127.0.0.1/$p" 2>/dev/null; then echo "$p"; return; fi
  done
  fail "no free port in $1-$(($1 + 200))"
}

# --- munge: a private key, socket and pid file in the temp dir --------------------------------
# Jobs of any user reach the socket; the key stays root's alone.
chmod 755 "$tmp"
mkdir -p "$tmp/munge"
chmod 755 "$tmp/munge"
if [[ -r /etc/munge/munge.key ]]; then
  cp /etc/munge/munge.key "$tmp/munge/munge.key"
else
  dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
fi
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket.2"
timeout 600 munged --foreground --force --socket="$socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/munged.log" --num-threads=2 >>"$tmp/munged.console" 2>&1 &
pids+=($!)
wait_for 20 "munged's socket" test -S "$socket"
if command -v munge >/dev/null && command -v unmunge >/dev/null; then
  timeout 10 munge --socket="$socket" -n | timeout 10 unmunge --socket="$socket" >/dev/null ||
    fail "munge round trip through $socket failed"
fi

# --- slurm.conf: one host, controller and compute node, on 127.0.0.1 ---------------------------
host="$(hostname -s)"
[[ -n "$host" ]] || fail "hostname -s is empty"
cpus="$(nproc)"
ctld_port="$(free_port 26817)"
slurmd_port="$(free_port $((ctld_port + 1)))"
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/out"
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=sightlinetest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
MpiDefault=none
ReturnToService=2
MinJobAge=600
InactiveLimit=0
KillWait=5
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

timeout 600 slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/slurmctld.console" 2>&1 &
pids+=($!)
wait_for 30 "slurmctld to answer" scontrol ping
timeout 600 slurmd -D -N "$host" -f "$SLURM_CONF" >>"$tmp/slurmd.console" 2>&1 &
pids+=($!)
node_idle() { [[ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" == idle* ]]; }
wait_for 60 "node $host to be idle" node_idle
say "cluster up: $host, $cpus cpus, slurmctld :$ctld_port, slurmd :$slurmd_port ($((SECONDS - started))s)"

# --- the sweep: 2 short scenarios x 2 variants x 2 seeds, in $shards array tasks ---------------
python3 - "$root/experiments/scenarios" "$tmp" <<'PY'
import json, sys
src, dst = sys.argv[1], sys.argv[2]
for name, steps in (("s1_trees", 40), ("s2_flying_obstacles", 30)):
    doc = json.load(open(f"{src}/{name}.json"))
    doc["steps"] = steps
    for sw in doc["main"].get("task_schedule", []):
        sw["step"] = min(sw["step"], steps)
    json.dump(doc, open(f"{dst}/{name}.json", "w"), indent=2)
PY
flags=(--scenarios "$tmp/s1_trees.json,$tmp/s2_flying_obstacles.json" --variants full,no_los
       --seeds 2 --samples 64 --horizon 10)
read -r array_id merge_id < <(timeout 60 "$root/scripts/slurm/submit" --out "$tmp/out" \
  --shards "$shards" --cpus 1 --time 10 --bin "$bin" -- "${flags[@]}")
say "submitted array job $array_id ($shards shards) and merge job $merge_id"

job_state() { scontrol show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n 's/^JobState=//p' | sort -u | paste -sd, -; }
merge_done() {
  local s; s="$(job_state "$merge_id")"
  [[ "$s" == COMPLETED || "$s" == FAILED || "$s" == CANCELLED || "$s" == TIMEOUT || "$s" == NODE_FAIL ]]
}
wait_for 300 "merge job $merge_id to finish" merge_done
array_state="$(job_state "$array_id")"
merge_state="$(job_state "$merge_id")"
[[ "$array_state" == COMPLETED ]] || fail "array job $array_id ended $array_state"
[[ "$merge_state" == COMPLETED ]] || fail "merge job $merge_id ended $merge_state"
cluster_s=$((SECONDS - started))

# Every shard wrote its own file; together they hold each run exactly once.
for ((i = 0; i < shards; i++)); do
  [[ -s "$tmp/out/runs-shard-$i.jsonl" ]] || fail "shard $i wrote no runs-shard-$i.jsonl"
done
runs="$(cat "$tmp"/out/runs-shard-*.jsonl | wc -l)"
unique="$(cat "$tmp"/out/runs-shard-*.jsonl |
  python3 -c 'import json,sys; print(len({(r["scenario"],r["variant"],r["seed"]) for r in map(json.loads,sys.stdin)}))')"
((runs == 8 && unique == 8)) || fail "shards hold $runs records, $unique distinct; want 8 and 8"

# The same sweep, unsharded, outside Slurm: byte-identical tables and report.
timeout 300 "$bin" sweep --quiet --threads 2 --out "$tmp/ref" "${flags[@]}"
[[ "$(cd "$tmp/ref" && ls table_*.json)" == "$(cd "$tmp/out" && ls table_*.json)" ]] ||
  fail "the Slurm merge's table files differ from the unsharded sweep's"
for f in "$tmp"/ref/table_*.json "$tmp/ref/report.md"; do
  cmp "$f" "$tmp/out/$(basename "$f")" || fail "$(basename "$f") differs between the Slurm merge and the unsharded sweep"
done
say "PASS: $shards shards + merge on Slurm in $((cluster_s))s (cluster start included)," \
    "tables and report.md identical to the unsharded sweep; total $((SECONDS - started))s"
