#!/usr/bin/env bash
# Instructions per Lander::step under callgrind (deterministic, unlike wall time on a shared
# machine). For each scalar type and mode it runs the probe once, replaying N steps of the
# segment, and counts only inside the probe's `run_steps` (--toggle-collect): the replayed
# steps and nothing of the setup, divided by N. (It used to difference a run of N steps and
# a run of 0, whose setups differed by tens of thousands of instructions: ±100–170 on the
# 272-step landing row.)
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

ir() { # Ir inside run_steps of one run
    valgrind --tool=callgrind --toggle-collect='*run_steps*' --callgrind-out-file="$1" "${@:2}" >/dev/null 2>&1
    callgrind_annotate "$1" 2>/dev/null | awk '/PROGRAM TOTALS/ && !d {gsub(",","",$1); print $1; d = 1}'
}

printf '%-6s %-8s %8s %14s\n' type mode steps Ir/step
for ty in f64 f32; do
    for mode in hover hover-late landing; do
        # The probe caps N at the segment length and says how many it replayed.
        steps=$("$BIN" lander "$ty" "$mode" "$N" | sed -n 's/.*replayed \([0-9]*\).*/\1/p')
        out="$OUT/$ty-$mode-$steps.out"
        total=$(ir "$out" "$BIN" lander "$ty" "$mode" "$steps")
        printf '%-6s %-8s %8d %14.0f\n' "$ty" "$mode" "$steps" "$(echo "$total / $steps" | bc -l)"
        if [[ "${ANNOTATE:-0}" == 1 && $ty == f64 ]]; then
            echo "--- top functions (inclusive), $ty $mode, $steps steps ---"
            callgrind_annotate --inclusive=yes "$out" 2>/dev/null | grep -E '^ *[0-9,]+ ' | sed -n '1,25p'
        fi
    done
done
