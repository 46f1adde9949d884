#!/usr/bin/env bash
# Runs qbal's libFuzzer targets (fuzz/) under ASan + UBSan, built by the `fuzz` preset (clang-16).
#   bash scripts/fuzz.sh --seconds 60     each target for 60 s (what the test command runs in CI)
#   bash scripts/fuzz.sh --runs 10000000  each target for 10 million executions (the long run)
#   bash scripts/fuzz.sh --runs 10000000 problem_file cases_csv   only the targets named
# Targets: the problem-file reader, the number and range parser, the cases-CSV reader and the
# command-line parser. Corpora are seeded from problems/ and the TOML, CSV and command-line examples
# of README.md and docs/, and kept in build/fuzz/corpus between runs. Every target runs, each
# within the same limit, as many at once as there are cores; a crash, a sanitizer report or an
# input slower than 1 s stops that target, leaves the input in build/fuzz/artifacts/ and makes
# this script fail.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

all_targets=(problem_file number_text cases_csv cli_args)
usage() { echo "usage: bash scripts/fuzz.sh --seconds N | --runs N [TARGET...] (targets: ${all_targets[*]})" >&2; exit 2; }
[ $# -ge 2 ] || usage
case "$1" in
  --seconds) limit=(-max_total_time="$2") ;;
  --runs) limit=(-runs="$2") ;;
  *) usage ;;
esac
[[ "$2" =~ ^[1-9][0-9]*$ ]] || usage
shift 2
# One target per core at a time: the CI's 60 s of each then take 60 s per core, not per target.
# FUZZ_JOBS overrides the count (nproc counts hyperthreads and ignores a container's CPU quota,
# and a fuzzer short of a core may trip the 1 s timeout).
parallel=${FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}
[[ "$parallel" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: FUZZ_JOBS=\"$parallel\" is not a positive integer" >&2; exit 2; }
if [ $# -eq 0 ]; then targets=("${all_targets[@]}"); else targets=("$@"); fi
declare -A chosen=()
for target in "${targets[@]}"; do
  known=0
  for name in "${all_targets[@]}"; do [ "$target" = "$name" ] && known=1; done
  [ "$known" -eq 1 ] || { echo "fuzz.sh: no target \"$target\"" >&2; usage; }
  [ -z "${chosen[$target]:-}" ] || { echo "fuzz.sh: target \"$target\" named twice" >&2; usage; }
  chosen[$target]=1
done

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"

build=build/fuzz
# Each ```LANG block of the docs becomes a seed of its own in DIR.
doc_blocks() {
  awk -v lang="$1" -v dir="$2" '
    $0 == "```" lang { n++; file = sprintf("%s/doc_%s_%d", dir, lang, n); inside = 1; next }
    /^```/ { inside = 0; next }
    inside { print > file }' README.md docs/*.md
}
seed_corpora() {
  local target
  for target in "${all_targets[@]}"; do mkdir -p "$build/corpus/$target"; done
  mkdir -p "$build/artifacts"
  cp problems/*.toml "$build/corpus/problem_file/"
  doc_blocks toml "$build/corpus/problem_file"
  cp problems/*.csv "$build/corpus/cases_csv/"
  doc_blocks csv "$build/corpus/cases_csv"
  local k=0
  for text in 7100 0.05 -1e-3 "+3" 1e308 4.9e-324 "0:360" " 1.5 : 2 " "-90:90" "1e3:1e4" "0.1:" ":2"; do
    printf '%s' "$text" > "$build/corpus/number_text/seed_$k"
    k=$((k + 1))
  done
  # Every qbal command line of the README and the docs (continuation lines joined), its words
  # separated by NUL bytes as fuzz_cli_args splits them.
  k=0
  while IFS= read -r line; do
    printf '%s' "$line" | tr -s ' ' '\0' > "$build/corpus/cli_args/doc_$k"
    k=$((k + 1))
  done < <(awk '/\\$/ { sub(/\\$/, ""); held = held $0; next }
                { line = held $0; held = "" }
                match(line, /(^|[ `\/])qbal [a-z]+/) { print substr(line, RSTART + (RSTART > 1) + 5) }' README.md docs/*.md |
           sed 's/`.*$//; s/ *#.*$//; s/ *$//' | grep -E '^(eval|batch|map|region|figures|limits|optimize|propagate)( |$)' | sort -u)
}
seed_corpora

# An interrupted or failed script leaves no fuzzer running: on its way out the script ends each
# target's subshell, which ends its fuzzer (a subshell does not pass a signal on by itself).
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
# Command lines to 512 bytes: that holds every documented one several times over, while CLI11
# copies each option's names for every argument it matches, so that at libFuzzer's default of
# 4096 bytes the target (one App for every input) slowed from 7000 to 1100 inputs/s as its inputs
# grew, repeating options.
max_len() { if [ "$1" = cli_args ]; then printf '%s\n' -max_len=512; fi; }
fuzz_target() {  # $1: target; its outcome goes to $build/artifacts/fuzz_$1.passed or .failed
  local target=$1 log="$build/artifacts/fuzz_$1.log" runs fuzzer status=0
  # 4 GB: libFuzzer purges the allocator's caches and quarantine every second once its memory
  # passes half the limit. With 2 GB, cli_args passed 1 GB after 5 million runs and slowed from
  # 4400 to 1400 inputs/s, with the allocator's madvise calls and page faults on top of perf's
  # profile (page faults are dear on this project's VM).
  # shellcheck disable=SC2046 # max_len prints one word or none
  "$build/fuzz/fuzz_$target" "${limit[@]}" $(max_len "$target") -timeout=1 -rss_limit_mb=4096 -print_final_stats=1 \
    -dict="fuzz/dict/$target.dict" -artifact_prefix="$build/artifacts/${target}_" \
    "$build/corpus/$target" >"$log" 2>&1 &
  fuzzer=$!
  trap 'kill "$fuzzer" 2>/dev/null; exit 143' TERM
  wait "$fuzzer" || status=$?
  if [ "$status" -eq 0 ]; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz_$target: $runs executions, 0 crashes, 0 sanitizer reports, 0 timeouts over 1 s" \
      >"$build/artifacts/fuzz_$target.passed"
  else
    { echo "fuzz_$target: FAILED, exit status $status (log: $log; an input that failed: $build/artifacts/${target}_*)"
      tail -n 30 "$log"; } >"$build/artifacts/fuzz_$target.failed"
  fi
}
running=0
for target in "${targets[@]}"; do
  rm -f "$build/artifacts/fuzz_$target".{passed,failed}
  if [ "$running" -ge "$parallel" ]; then wait -n || true; running=$((running - 1)); fi
  fuzz_target "$target" &
  running=$((running + 1))
done
wait
status=0
for target in "${targets[@]}"; do
  if [ -f "$build/artifacts/fuzz_$target.passed" ]; then
    cat "$build/artifacts/fuzz_$target.passed"
  else
    cat "$build/artifacts/fuzz_$target.failed" >&2 2>/dev/null || echo "fuzz_$target: FAILED (no outcome)" >&2
    status=1
  fi
done
exit $status
