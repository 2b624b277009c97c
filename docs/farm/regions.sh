#!/usr/bin/env bash
# A render farm on one machine: the first pass of TILES regions in parallel processes
# (xargs -P), their caches merged, then the whole image rendered from the merged cache.
#
#   docs/farm/regions.sh WORKDIR [render options...]
#   RENDER=target/release/render JOBS=8 TILES=9 docs/farm/regions.sh out-farm --scene atrium
#
# Environment: RENDER, the render command (default: `cargo run --release --quiet --example
# render --`); TILES, the regions (any number; default 4); JOBS, processes
# at once (default: TILES); FINAL, `readonly` (default: the merged cache as it is) or `fill`
# (a first pass over the whole image adds what the regions missed).
# The render options must be the same for every step: they shape the records, and a cache
# made with others is refused as stale. With GNU parallel instead of xargs:
#   parallel -j "$JOBS" $RENDER "$@" --tile {}/"$TILES" --cache-out "$work"/tile-{}.irc \
#     --out "$work"/tile-{} ::: $(seq 0 $((TILES - 1)))
# docs/farm.md explains what is deterministic and why.
set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: $0 WORKDIR [render options...]" >&2
    exit 2
fi
work=$1
shift
read -r -a render <<< "${RENDER:-cargo run --release --quiet --example render --}"
tiles=${TILES:-4}
jobs=${JOBS:-$tiles}
mkdir -p "$work"

# 1. The regions: one process per tile, JOBS at a time. Each writes its own cache file.
seq 0 $((tiles - 1)) | xargs -P "$jobs" -I{} "${render[@]}" "$@" \
    --tile "{}/$tiles" --cache-out "$work/tile-{}.irc" --out "$work/tile-{}"

# 2. The merge: the same file, bit for bit, whatever the order of the inputs.
inputs=()
for i in $(seq 0 $((tiles - 1))); do
    inputs+=("$work/tile-$i.irc")
done
"${render[@]}" merge --out "$work/merged.irc" "${inputs[@]}"

# 3. The whole image from the merged cache.
case "${FINAL:-readonly}" in
    readonly) "${render[@]}" "$@" --cache-in "$work/merged.irc" --cache-readonly --out "$work/final" ;;
    fill) "${render[@]}" "$@" --cache-in "$work/merged.irc" --out "$work/final" ;;
    *) echo "FINAL is readonly or fill, not '$FINAL'" >&2; exit 2 ;;
esac
