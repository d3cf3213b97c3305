#!/usr/bin/env bash
# The merge after a sharded sightline sweep: tables and report.md from every runs-shard-*.jsonl.
#
# Usage (scripts/slurm/submit queues it with --dependency=afterok:<array job>):
#   sbatch --dependency=afterok:JOBID --export=ALL,SIGHTLINE_BIN=/abs/path/to/sightline \
#          scripts/slurm/merge.sbatch OUT [MORE_DIRS...]
#
# Runs `sightline merge OUT [MORE_DIRS...] --out OUT`: records are deduplicated by
# (scenario, variant, seed), and the tables equal an unsharded sweep's byte for byte.
#SBATCH --job-name=sightline-merge
#SBATCH --cpus-per-task=1
set -euo pipefail

if (($# < 1)); then
  echo "merge.sbatch: usage: sbatch merge.sbatch OUT [MORE_DIRS...]" >&2
  exit 2
fi
out="$1"
bin="${SIGHTLINE_BIN:-}"
if [[ -z "$bin" ]]; then
  bin="$(command -v sightline || true)"
  [[ -n "$bin" ]] || bin="${SLURM_SUBMIT_DIR:-.}/build/bin/sightline"
fi
exec "$bin" merge "$@" --out "$out"
