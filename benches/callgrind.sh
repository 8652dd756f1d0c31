#!/usr/bin/env bash
# Instructions per Lander::step under callgrind (deterministic, unlike wall time on a shared
# machine). For each scalar type and mode it runs the probe twice, replaying N steps of the
# segment and replaying 0, and divides the difference in total instructions (Ir) by N.
#   bash benches/callgrind.sh            # N = 1000 hover steps; all landing steps
#   ANNOTATE=1 bash benches/callgrind.sh # also print the top functions of the f64 runs
# Modes: hover (the UKF running, the range latency being measured from the dither), hover-late
# (30 s later: the latency measured, no dither), landing.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-1000}
OUT=${OUT:-target/callgrind}
mkdir -p "$OUT"
cargo bench --bench probe --no-run >/dev/null 2>&1 || cargo bench --bench probe --no-run
BIN=$(cargo bench --bench probe --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "probe" and m.get("executable"):
        print(m["executable"])')

ir() { # total Ir of one run
    valgrind --tool=callgrind --callgrind-out-file="$1" "${@:2}" >/dev/null 2>&1
    callgrind_annotate "$1" 2>/dev/null | awk '/PROGRAM TOTALS/ && !d {gsub(",","",$1); print $1; d = 1}'
}

printf '%-6s %-8s %8s %14s\n' type mode steps Ir/step
for ty in f64 f32; do
    for mode in hover hover-late landing; do
        # The probe caps N at the segment length and says how many it replayed.
        steps=$("$BIN" lander "$ty" "$mode" "$N" | sed -n 's/.*replayed \([0-9]*\).*/\1/p')
        base=$(ir "$OUT/$ty-$mode-0.out" "$BIN" lander "$ty" "$mode" 0)
        full=$(ir "$OUT/$ty-$mode-$steps.out" "$BIN" lander "$ty" "$mode" "$steps")
        printf '%-6s %-8s %8d %14.0f\n' "$ty" "$mode" "$steps" "$(echo "($full - $base) / $steps" | bc -l)"
        if [[ "${ANNOTATE:-0}" == 1 && $ty == f64 ]]; then
            # Collect only inside run_steps (the replayed steps), for a clean profile.
            valgrind --tool=callgrind --toggle-collect='*run_steps*' \
                --callgrind-out-file="$OUT/$ty-$mode-only.out" "$BIN" lander "$ty" "$mode" "$steps" >/dev/null 2>&1
            echo "--- top functions (inclusive), $ty $mode, $steps steps only ---"
            callgrind_annotate --inclusive=yes "$OUT/$ty-$mode-only.out" 2>/dev/null | grep -E '^ *[0-9,]+ ' | sed -n '1,25p'
        fi
    done
done
