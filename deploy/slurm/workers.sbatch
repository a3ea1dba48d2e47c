#!/bin/bash
# A job array of shearjam pull workers (docs/cluster.md). Each array task is one worker process
# that claims jobs from the server until the queue stays empty or its allocation nears its end;
# the last job it holds is checkpointed and handed back, so the next task resumes it.
#
#   sbatch --export=ALL,SHEARJAM_SERVER=http://HEAD:8080 deploy/slurm/workers.sbatch
#   sbatch --array=0-31 --time=04:00:00 --cpus-per-task=8 ... deploy/slurm/workers.sbatch
#
# Settings (environment):
#   SHEARJAM_SERVER         server URL (required; the compute nodes must reach it)
#   SHEARJAM_TOKEN_FILE     file with the bearer token, if the server has one
#   SHEARJAM_WORKER         worker executable (default: shearjam-worker on PATH)
#   SHEARJAM_IMAGE          an Apptainer image (deploy/apptainer/shearjam.def) to run it from
#   SHEARJAM_EXIT_WHEN_IDLE seconds without a job before the task ends (default 300)
#   SHEARJAM_END_MARGIN     seconds of the allocation kept for the hand-back (default 60)
# The thread count comes from --cpus-per-task (SLURM_CPUS_PER_TASK) inside the worker.
#SBATCH --job-name=shearjam-workers
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=shearjam-worker-%A_%a.log
# Slurm sends SIGUSR1 to this script 120 s before the limit. The worker runs in the foreground
# (exec) and so receives it itself: it stops its job at the next block, checkpoints, releases it
# and exits 3. --time-limit below normally gets there first; the signal is the safety net.
#SBATCH --signal=B:USR1@120
set -euo pipefail

: "${SHEARJAM_SERVER:?set SHEARJAM_SERVER to the server URL (sbatch --export=ALL,SHEARJAM_SERVER=...)}"
margin=${SHEARJAM_END_MARGIN:-60}

# Seconds left in this allocation: from SLURM_JOB_END_TIME (epoch, Slurm >= 21.08), else from
# squeue's time-left field ([D-]HH:MM:SS, MM:SS or UNLIMITED); empty when neither says.
time_left() {
  if [ -n "${SLURM_JOB_END_TIME:-}" ]; then
    echo $((SLURM_JOB_END_TIME - $(date +%s)))
    return
  fi
  local left
  left=$(squeue -h -j "${SLURM_JOB_ID:-0}" -o %L 2>/dev/null || true)
  case "$left" in
    ""|UNLIMITED|NOT_SET|INVALID) return ;;
  esac
  local days=0
  if [[ $left == *-* ]]; then days=${left%%-*}; left=${left#*-}; fi
  local IFS=:
  # shellcheck disable=SC2206
  local parts=($left) secs=0 p
  for p in "${parts[@]}"; do secs=$((secs * 60 + 10#$p)); done
  echo $((days * 86400 + secs))
}

limit_args=()
left=$(time_left)
if [ -n "$left" ]; then
  if [ "$left" -le "$margin" ]; then
    echo "workers.sbatch: only ${left}s left in the allocation; not starting" >&2
    exit 3
  fi
  limit_args=(--time-limit "$((left - margin))")
fi

name="slurm-${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-local}}_${SLURM_ARRAY_TASK_ID:-0}"
worker=("${SHEARJAM_WORKER:-shearjam-worker}")
if [ -n "${SHEARJAM_IMAGE:-}" ]; then
  worker=(apptainer run --app worker "$SHEARJAM_IMAGE")
fi

# The worker command line (tests/deploy/ runs this script as it stands, outside Slurm).
exec "${worker[@]}" serve --name "$name" --exit-when-idle "${SHEARJAM_EXIT_WHEN_IDLE:-300}" "${limit_args[@]}"
