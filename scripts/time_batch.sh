#!/usr/bin/env bash
# Times `qbal batch` end to end (read CSV, evaluate on all cores, write results.csv, results.json
# summary and report.html) on a generated cases file, and prints rows/s and peak memory.
#   bash scripts/time_batch.sh [ROWS] [QBAL]
# ROWS defaults to 1000000, QBAL to build/release/qbal. The cases are pseudo-random but seeded
# (awk srand(42)), so every run times the same file; 3% of the rows are malformed on purpose
# (e >= 1, a non-number, a missing field) to include the error path.
set -euo pipefail

source "$(dirname "${BASH_SOURCE[0]}")/timing_common.sh"
timing_setup time_batch 1000000 "${1:-}" "${2:-}"

# LEO to GSO; perigee kept at least 100 km above the surface (6478.137 km) so the good rows are valid.
generate_cases 42 "a_km,e,i_deg,h_deg,g_deg" '
    a = 6878 + rand() * 35300
    e = rand() * (1 - 6478.137 / a)
    i = 0.5 + rand() * 179
    h = rand() * 360
    g = rand() * 360
    r = k % 100
    if (r == 17) printf "%.3f,%.6f,%.3f,%.3f,%.3f\n", a, 1 + e, i, h, g
    else if (r == 53) printf "%.3f,%.6fx,%.3f,%.3f,%.3f\n", a, e, i, h, g
    else if (r == 89) printf "%.3f,%.6f,%.3f,%.3f\n", a, e, i, h
    else printf "%.3f,%.6f,%.3f,%.3f,%.3f\n", a, e, i, h, g'
echo "time_batch: $rows rows, $(du -h "$cases" | cut -f1) of CSV, $(nproc) cores, load average $(cut -d' ' -f1 /proc/loadavg)"

/usr/bin/time -v -o "$work/time.txt" "$qbal" batch "$cases" --out "$work/out" --theta-deg 0:360 > "$work/stdout.txt"
cat "$work/stdout.txt"

wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0; for (k = 1; k <= n; k++) s = s * 60 + t[k]; print s }' "$work/time.txt")
cpu_s=$(awk -F': ' '/User time|System time/ { s += $2 } END { print s }' "$work/time.txt")
rss_kb=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$work/time.txt")
awk -v rows="$rows" -v wall="$wall" -v cpu="$cpu_s" -v rss="$rss_kb" -v csv="$(du -h "$work/out/results.csv" | cut -f1)" 'BEGIN {
  printf "time_batch: %.2f s wall, %.0f rows/s, %.2f s CPU (user + sys), peak memory %.0f MiB, results.csv %s\n",
         wall, rows / wall, cpu, rss / 1024, csv
}'
# Other work on the machine stretches the wall time, not the CPU time: say so when it was busy.
load=$(cut -d' ' -f1 /proc/loadavg)
awk -v load="$load" -v cores="$(nproc)" 'BEGIN {
  if (load > cores) printf "time_batch: note: load average %s on %d cores during the run; the wall time is not representative\n", load, cores
}'
