#!/usr/bin/env bash
# Wall time of a whole `qbal map` run of 1000 x 1000 cells (problem file read, grid evaluated on every
# core, CSV and JSON written, and, unless --no-picture, the PNG and SVG drawn by gnuplot), best of
# three runs. The computation alone is timed by bench/bench_map.cpp.
#   bash scripts/time_map.sh [BUILD_DIR]            (default build/release)
#   bash scripts/time_map.sh [BUILD_DIR] --shadow   one run of the full-year map with the cylindrical
#                                                   shadow (problems/leo_year_shadow.toml), CSV + JSON
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$here/build/release"
shadow=false
for arg in "$@"; do
  case "$arg" in
    --shadow) shadow=true ;;
    -*) echo "time_map.sh: unknown option '$arg' (allowed: --shadow)" >&2; exit 2 ;;
    *) build=$arg ;;
  esac
done
qbal="$build/qbal"
[ -x "$qbal" ] || { echo "no qbal binary at $qbal (build first)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

wall_time() {  # prints the wall time in seconds of one run of "$@"; its progress lines are dropped
  local start end
  start=$(date +%s.%N)
  "$@" >/dev/null 2>"$out/stderr" || { cat "$out/stderr" >&2; exit 1; }
  end=$(date +%s.%N)
  printf '%.3f' "$(echo "$end - $start" | bc)"
}

best_of_three() {  # prints the least wall time in seconds of three runs of "$@"
  local best="" t
  for _ in 1 2 3; do
    t=$(wall_time "$@") || exit 1
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc)" -eq 1 ]; then best=$t; fi
  done
  printf '%s' "$best"
}

if $shadow; then
  map=("$qbal" map "$here/problems/leo_year_shadow.toml" --x e --y g_deg --nx 1000 --ny 1000 --out "$out" --no-picture)
  echo "qbal map with the cylindrical shadow, full year, 1000 x 1000 cells, $(nproc) cores (one run):"
  t=$(wall_time "${map[@]}") || exit 1
  echo "  CSV + JSON only (--no-picture): $t s"
  echo "  CSV size: $(du -h "$out/map_e_g_deg.csv" | cut -f1)"
  exit 0
fi
map=("$qbal" map "$here/problems/leo_paper.toml" --x e --y g_deg --nx 1000 --ny 1000 --out "$out")
echo "qbal map, 1000 x 1000 cells, $(nproc) cores (best of 3):"
t=$(best_of_three "${map[@]}" --no-picture) || exit 1
echo "  CSV + JSON only (--no-picture): $t s"
t=$(best_of_three "${map[@]}") || exit 1
echo "  CSV + JSON + PNG + SVG:         $t s"
echo "  CSV size: $(du -h "$out/map_e_g_deg.csv" | cut -f1)"
