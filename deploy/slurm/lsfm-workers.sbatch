#!/usr/bin/env bash
# N lsfm workers on Slurm against one shared queue: one worker per task, each with the
# task's cores, all claiming sections of the same PostgreSQL queue and writing into the
# same store (a file system every node mounts, the API's --data, or an S3-compatible
# bucket, s3://BUCKET/PREFIX, with AWS_ACCESS_KEY_ID, AWS_SECRET_ACCESS_KEY, AWS_REGION
# and, for a store other than AWS, AWS_ENDPOINT_URL exported like LSFM_QUEUE).
#
#   export LSFM_QUEUE=postgres://lsfm:...@db.example.internal/lsfm   # not on the command line
#   sbatch --ntasks=8 --cpus-per-task=16 deploy/slurm/lsfm-workers.sbatch /shared/lsfm
#   sbatch --ntasks=8 --cpus-per-task=16 deploy/slurm/lsfm-workers.sbatch s3://lab-results/lsfm
#
# scancel (or the time limit) sends SIGTERM: each worker gives its section back at once
# (--signal gives them a minute's notice before the limit). Add --exit-idle-s to end the
# allocation once the queue has been empty that long.
#SBATCH --job-name=lsfm-workers
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --signal=TERM@60
#SBATCH --output=lsfm-workers-%j.out
set -euo pipefail

store="${1:?usage: sbatch lsfm-workers.sbatch STORE [extra lsfm worker flags]}"
shift
: "${LSFM_QUEUE:?export LSFM_QUEUE=postgres://... (the queue shared with lsfm serve --queue)}"
export LSFM_QUEUE
lsfm="${LSFM_BIN:-lsfm}"
command -v "$lsfm" >/dev/null || { echo "no $lsfm on PATH (set LSFM_BIN)"; exit 1; }

# srun starts one worker per task; the queue reads LSFM_QUEUE from the environment
exec srun --kill-on-bad-exit=0 --cpus-per-task="${SLURM_CPUS_PER_TASK:-1}" \
  "$lsfm" worker --store "$store" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
