#!/usr/bin/env bash
# One shard of a sightline sweep, run as a Slurm array task.
#
# Usage (scripts/slurm/submit does this, then queues the merge):
#   sbatch --array=0-$((N-1)) [--cpus-per-task=C] [--time=T] [--partition=P] \
#          --export=ALL,SIGHTLINE_BIN=/abs/path/to/sightline \
#          scripts/slurm/sweep.sbatch OUT [sweep flags: --scenarios ... --variants ... --seeds ...]
#
# Array task I of N runs the runs whose index in the sweep's fixed (scenario, variant, seed)
# order is I modulo N and appends them to OUT/runs-shard-I.jsonl. `sightline sweep` reads I
# and N from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT and its thread count from
# SLURM_CPUS_PER_TASK, so the array must be 0-(N-1) with step 1 (a "%K" throttle is fine).
# Every task gets the same sweep flags. A task that is killed or preempted loses at most its
# runs in flight: submitting the same array again skips what is recorded.
# OUT must be on a file system that every node sees.
#SBATCH --job-name=sightline-sweep
#SBATCH --cpus-per-task=1
set -euo pipefail

if (($# < 1)); then
  echo "sweep.sbatch: usage: sbatch --array=0-(N-1) sweep.sbatch OUT [sweep flags]" >&2
  exit 2
fi
out="$1"
shift
if [[ -z "${SLURM_ARRAY_TASK_ID:-}" || -z "${SLURM_ARRAY_TASK_COUNT:-}" ]]; then
  echo "sweep.sbatch: not an array task (submit with sbatch --array=0-(N-1))" >&2
  exit 2
fi
# Shard I must be the task id itself: --array=0-(N-1), no offset, no step.
if [[ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ||
      "${SLURM_ARRAY_TASK_MAX:-}" != "$((SLURM_ARRAY_TASK_COUNT - 1))" ]]; then
  echo "sweep.sbatch: the array must be 0-$((SLURM_ARRAY_TASK_COUNT - 1)) (got" \
       "${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}, ${SLURM_ARRAY_TASK_COUNT} tasks)" >&2
  exit 2
fi
bin="${SIGHTLINE_BIN:-}"
if [[ -z "$bin" ]]; then
  bin="$(command -v sightline || true)"
  [[ -n "$bin" ]] || bin="${SLURM_SUBMIT_DIR:-.}/build/bin/sightline"
fi
echo "sweep.sbatch: shard ${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT} on $(hostname -s)," \
     "${SLURM_CPUS_PER_TASK:-?} cpus: $bin sweep --out $out $*" >&2
exec "$bin" sweep --out "$out" "$@"
