#!/usr/bin/env bash
# Wall time of a whole `qbal map` run of 1000 x 1000 cells (problem file read, grid evaluated on every
# core, CSV and JSON written, and, unless --no-picture, the PNG and SVG drawn by gnuplot), best of
# three runs. The computation alone is timed by bench/bench_map.cpp.
#   bash scripts/time_map.sh [BUILD_DIR]      (default build/release)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
qbal="${1:-$here/build/release}/qbal"
[ -x "$qbal" ] || { echo "no qbal binary at $qbal (build first)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

best_of_three() {  # prints the least wall time in seconds of three runs of "$@"
  local best=""
  for _ in 1 2 3; do
    local start end t
    start=$(date +%s.%N)
    "$@" >/dev/null
    end=$(date +%s.%N)
    t=$(echo "$end - $start" | bc)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc)" -eq 1 ]; then best=$t; fi
  done
  printf '%.3f' "$best"
}

map=("$qbal" map "$here/problems/leo_paper.toml" --x e --y g_deg --nx 1000 --ny 1000 --out "$out")
echo "qbal map, 1000 x 1000 cells, $(nproc) cores (best of 3):"
echo "  CSV + JSON only (--no-picture): $(best_of_three "${map[@]}" --no-picture) s"
echo "  CSV + JSON + PNG + SVG:         $(best_of_three "${map[@]}") s"
echo "  CSV size: $(du -h "$out/map_e_g_deg.csv" | cut -f1)"
