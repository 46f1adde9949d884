# Sourced by scripts/time_batch.sh and scripts/time_workers.sh: what both do before they time a
# run of qbal on a generated cases file.
#
# timing_setup NAME DEFAULT_ROWS [ROWS] [QBAL]: sets here (the source tree), rows, qbal (default
# build/release/qbal, which must be executable: otherwise exits 2 naming NAME), work (a scratch
# directory removed at exit) and cases (the cases file's path in it).
timing_setup() {
  local name=$1 default_rows=$2
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  rows=${3:-$default_rows}
  qbal=${4:-$here/build/release/qbal}
  [ -x "$qbal" ] || { echo "$name: no qbal binary at $qbal (build it, or pass its path)" >&2; exit 2; }
  work=$(mktemp -d)
  # A trap set in a function is the shell's: it runs when the sourcing script exits.
  trap 'rm -rf "$work"' EXIT
  cases=$work/cases.csv
}

# generate_cases SEED HEADER ROW: writes $cases: the CSV header line HEADER, then $rows rows, each
# printed by the awk statements ROW with k the row's index (0-based) and rand() seeded by SEED, so
# that every run times the same file.
generate_cases() {
  awk -v n="$rows" -v header="$2" "BEGIN {
  srand($1)
  print header
  for (k = 0; k < n; k++) {
$3
  }
}" > "$cases"
}
