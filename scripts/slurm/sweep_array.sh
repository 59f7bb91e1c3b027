#!/usr/bin/env bash
# One shard of a recede sweep as a Slurm job-array task. Submit with
#   sbatch --array=1-N --export=ALL,RECEDE=...,EXPERIMENT=...,OUT_BASE=...,SHARDS=N sweep_array.sh
# then merge:  recede bench merge OUT_BASE/merged.db OUT_BASE/shard*/results.db
# Task I runs `recede bench EXPERIMENT --shard I/N --out OUT_BASE/shardI`; rerunning a failed task
# resumes it (finished runs are skipped by run key). See docs/benchmarks.md.
#SBATCH --job-name=recede-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=recede-sweep-%A_%a.out
set -euo pipefail
: "${RECEDE:=recede}" "${EXPERIMENT:?set EXPERIMENT}" "${OUT_BASE:?set OUT_BASE}"
: "${SLURM_ARRAY_TASK_ID:?not a job-array task}"
N="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set SHARDS}}"
I="${SLURM_ARRAY_TASK_ID}"
exec "${RECEDE}" bench "${EXPERIMENT}" --shard "${I}/${N}" --out "${OUT_BASE}/shard${I}"
