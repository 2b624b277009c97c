#!/usr/bin/env bash
# The 4-region workflow as a Slurm array job, with the commands of docs/farm/regions.sh:
#
#   regions=$(sbatch --parsable --array=0-3 docs/farm/slurm-regions.sbatch WORKDIR [options...])
#   sbatch --dependency=afterok:"$regions" --export=ALL,STEP=final \
#       docs/farm/slurm-regions.sbatch WORKDIR [options...]
#
# Each array task renders the first pass of tile SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT
# and saves its cache; the final job (STEP=final) merges the tiles' caches and renders the
# whole image from the result. WORKDIR must be on a file system every node sees; RENDER is
# the render command (a binary built once: `cargo build --release -p irradiance-cache-tracer
# --bin render` gives target/release/render). Every step needs the same render options.
# Another grid (--array=0-8) needs TILES=9 in the final job's --export (the array tasks read
# SLURM_ARRAY_TASK_COUNT).
#SBATCH --job-name=ic-regions
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=ic-regions-%A_%a.log
set -euo pipefail

work=$1
shift
read -r -a render <<< "${RENDER:-target/release/render}"
tiles=${TILES:-${SLURM_ARRAY_TASK_COUNT:-4}}
threads=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$work"

if [ "${STEP:-region}" = region ]; then
    i=${SLURM_ARRAY_TASK_ID:?run as an array job, sbatch --array=0-3}
    "${render[@]}" "$@" --threads "$threads" --tile "$i/$tiles" \
        --cache-out "$work/tile-$i.irc" --out "$work/tile-$i"
else
    inputs=()
    for i in $(seq 0 $((tiles - 1))); do
        inputs+=("$work/tile-$i.irc")
    done
    "${render[@]}" merge --out "$work/merged.irc" "${inputs[@]}"
    "${render[@]}" "$@" --threads "$threads" --cache-in "$work/merged.irc" --cache-readonly \
        --out "$work/final"
fi
