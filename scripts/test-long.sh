#!/usr/bin/env bash
# The long randomized runs of quadland-core, which the ordinary test command keeps short:
#   * tests/generator_random.rs: 10^6 seeded landings (10^4 normally), on 2 threads;
#   * tests/fuzz_entry_points.rs: 100x the proptest cases, 419 200 in all (8 properties x
#     51 200 + 2 x 4 800; 4 192 normally).
# Both are switched on by QUADLAND_LONG_TESTS=1 and run in release. Their duration is not
# measured yet: the summary line records it.
#
#   bash scripts/test-long.sh           # the long runs
#   bash scripts/test-long.sh --smoke   # the same commands at the ordinary sizes (minutes):
#                                       # checks this script, not the long claim
#
# Prints one summary line at the end, e.g.
#   test-long PASS 2026-12-15T06:00Z abc1234: generator_random 1000000 cases (L landed,
#   S skipped) T s; fuzz_entry_points 11 tests, 419200 proptest cases, T s
# and writes it to target/test-long/last.txt; the line is what BENCHMARKS.md records as the
# last pass. Exit status: 0 when both pass, 1 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."

mode=long
case "${1:-}" in
  "") ;;
  --smoke) mode=smoke ;;
  -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "usage: bash scripts/test-long.sh [--smoke]" >&2; exit 2 ;;
esac
if [ "$mode" = long ]; then
  export QUADLAND_LONG_TESTS=1
else
  unset QUADLAND_LONG_TESTS
fi
unset PROPTEST_CASES # the fuzz suite's own sizes, not an inherited override

out=target/test-long
mkdir -p "$out"
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git status --porcelain --untracked-files=no 2>/dev/null | head -1)
[ -n "$dirty" ] && commit="$commit+dirty"
started=$(date -u +%Y-%m-%dT%H:%MZ)

echo "==> build (release): quadland-core tests generator_random, fuzz_entry_points"
cargo test --release -p quadland-core --test generator_random --test fuzz_entry_points --no-run

# run NAME: runs one test binary, its output to $out/NAME.log; sets secs and ok.
run() {
  local name=$1 t0
  echo "==> $name ($mode)"
  t0=$(date +%s)
  if cargo test --release -p quadland-core --test "$name" -- --nocapture >"$out/$name.log" 2>&1; then
    ok=1
  else
    ok=0
  fi
  secs=$(($(date +%s) - t0))
  grep -E '^test result:' "$out/$name.log" || true
  [ "$ok" = 1 ] || { echo "$name FAILED, see $out/$name.log:" >&2; tail -30 "$out/$name.log" >&2; }
}

run generator_random
gen_ok=$ok gen_secs=$secs
# generator_random prints "cases N landed L skipped S {...}; ...".
gen_cases=$(sed -n 's/^cases \([0-9]*\) landed \([0-9]*\) skipped \([0-9]*\).*/\1 cases (\2 landed, \3 skipped)/p' "$out/generator_random.log" | tail -1)
[ -n "$gen_cases" ] || gen_cases="(no case count printed)"

run fuzz_entry_points
fuzz_ok=$ok fuzz_secs=$secs
fuzz_props=$(sed -n 's/^test result: ok\. \([0-9]*\) passed.*/\1/p' "$out/fuzz_entry_points.log" | tail -1)
# Cases: each proptest block's `config(N)` times its #[test]s, from the suite's source,
# x100 in the long mode (what `cases()` in the suite does with QUADLAND_LONG_TESTS=1).
per=1
[ "$mode" = long ] && per=100
fuzz_cases=$(awk -v per="$per" '
  /proptest_config\(config\([0-9]+\)\)/ { match($0, /config\([0-9]+\)/); n = substr($0, RSTART + 7, RLENGTH - 8); next }
  /^}/ { n = 0 }
  /#\[test\]/ && n > 0 { total += n * per }
  END { print total + 0 }' crates/quadland-core/tests/fuzz_entry_points.rs)

status=PASS
[ "$gen_ok" = 1 ] && [ "$fuzz_ok" = 1 ] || status=FAIL
label="test-long"
[ "$mode" = smoke ] && label="test-long --smoke"
line="$label $status $started $commit: generator_random $gen_cases ${gen_secs} s; fuzz_entry_points ${fuzz_props:-?} tests, $fuzz_cases proptest cases, ${fuzz_secs} s"
echo "$line" | tee "$out/last.txt"
[ "$status" = PASS ]
