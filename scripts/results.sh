#!/usr/bin/env bash
# Regenerates docs/results.md: every reproducible number README.md and BENCHMARKS.md quote
# (not the timings), each as the exact command and its stdout verbatim, with the
# `wall time:` lines removed, and the command's exit code.
#
#   bash scripts/results.sh                  # everything (the three 1000-run campaigns and the
#                                            # two 1000-run ablations take the longest: a few
#                                            # minutes each on 2 cores)
#   bash scripts/results.sh --quick          # only the fast items: the single runs, the
#                                            # fig6-oscillating sweeps, size_of/no_alloc;
#                                            # the campaigns are written as "not regenerated"
#   bash scripts/results.sh --campaign-n 200 # the campaigns at 200 runs instead of 1000
#                                            # (the document says so); with --quick, runs
#                                            # the fast items and these shorter campaigns
#   bash scripts/results.sh --firmware       # with --quick: run scripts/firmware-qemu.sh too
#                                            # (the full mode always runs it, ~2 min)
#   bash scripts/results.sh --callgrind      # also run benches/callgrind.sh (valgrind;
#                                            # builds the bench profile)
#   bash scripts/results.sh --only-campaign proposed   # run only this campaign (of
#                                            # proposed, px4, divergence); the others are
#                                            # marked "not regenerated"
#
# With --quick and without --firmware, the firmware section shows the last report of
# scripts/firmware-qemu.sh (examples/firmware-cortex-m4/target/qemu-report/) if there is one,
# marked as such.
# The script is idempotent: the same tree gives the same document (timings of each item go
# to target/results/timings.txt, not into the document). The document is written to a
# temporary file and moved into place at the end, so an interrupted run leaves the old one.
# crates/quadland-sim/tests/results_doc.rs checks the committed document against the binary.
set -uo pipefail
cd "$(dirname "$0")/.."

quick=0 campaign_n=1000 firmware=0 callgrind=0 only_campaign=""
full_firmware=1 campaigns_asked=0
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 full_firmware=0 ;;
    --campaign-n) campaign_n=${2:?--campaign-n needs a number}; campaigns_asked=1; shift ;;
    --firmware) firmware=1 ;;
    --callgrind) callgrind=1 ;;
    --only-campaign) only_campaign=${2:?--only-campaign needs proposed, px4 or divergence}; shift ;;
    -h|--help) sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "usage: bash scripts/results.sh [--quick] [--campaign-n N] [--only-campaign C] [--firmware] [--callgrind]" >&2; exit 2 ;;
  esac
  shift
done
[ "$full_firmware" = 1 ] && firmware=1
case "$only_campaign" in ''|proposed|px4|divergence) ;; *) echo "--only-campaign: proposed, px4 or divergence, not $only_campaign" >&2; exit 2 ;; esac
case "$campaign_n" in ''|*[!0-9]*) echo "--campaign-n: not a number: $campaign_n" >&2; exit 2 ;; esac

doc=docs/results.md
tmp=$(mktemp "${doc}.XXXXXX")
trap 'rm -f "$tmp"' EXIT
logdir=target/results
mkdir -p "$logdir"
timings=$logdir/timings.txt
: >"$timings"

commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
# The document itself does not count as a change of the tree it describes.
if [ -n "$(git status --porcelain --untracked-files=no -- . ":(exclude)$doc" 2>/dev/null)" ]; then
  commit="$commit+uncommitted changes"
fi

echo "==> cargo build --release -p quadland-sim" >&2
cargo build --release -p quadland-sim >&2 || { echo "build failed" >&2; exit 1; }
BIN=target/release/quadland

status=0
wfail=0 # set when a write to the document failed (e.g. a full disk): the old one is kept
t_all=$(date +%s)

# section ID TITLE TEXT: the heading, the item marker the test looks for, a description.
section() {
  printf '\n## %s\n<!-- item: %s -->\n\n%s\n\n' "$2" "$1" "$3" >>"$tmp" || wfail=1
}

# emit COMMAND_TEXT OUTPUT_FILE RC: the command block, the output block, the exit code.
emit() {
  {
    printf '```sh\n%s\n```\n\n```text\n' "$1"
    cat "$2"
    printf '```\n\nExit code: %s.\n' "$3"
  } >>"$tmp" || wfail=1
}

# timed ID SECONDS: records how long an item took (not in the document: a timing).
timed() { printf '%-28s %6d s\n' "$1" "$2" | tee -a "$timings" >&2; }

# run ID TITLE TEXT ARGS...: runs `quadland ARGS`, stdout without the wall-time lines.
run() {
  local id=$1 title=$2 text=$3 t0 rc
  shift 3
  echo "==> quadland $*" >&2
  t0=$(date +%s)
  "$BIN" "$@" >"$logdir/$id.out" 2>"$logdir/$id.err"
  rc=$?
  timed "$id" $(($(date +%s) - t0))
  grep -v '^wall time:' "$logdir/$id.out" >"$logdir/$id.txt"
  # 0 and 2 are results (landed or not, sweep with or without hard runs); 1 is an error
  # (bad scenario or key) and anything else a crash (101: a panic, e.g. stdout not
  # writable): the numbers are missing, the script fails.
  if [ "$rc" != 0 ] && [ "$rc" != 2 ]; then
    echo "quadland $* failed:" >&2
    cat "$logdir/$id.err" >&2
    status=1
  fi
  section "$id" "$title" "$text"
  emit "quadland $*" "$logdir/$id.txt" "$rc"
}

# skipped ID TITLE TEXT COMMAND WHY: a section whose command was not run this time.
skipped() {
  section "$1" "$2" "$3"
  printf '```sh\n%s\n```\n\nNot regenerated by this run (%s).\n' "$4" "$5" >>"$tmp" || wfail=1
}

# ---------------------------------------------------------------------------------------
{
  echo "# Results"
  echo
  echo "<!-- Generated by scripts/results.sh; do not edit by hand, re-run the script. -->"
  echo
  echo "Generated by \`bash scripts/results.sh$([ $quick = 1 ] && echo ' --quick')$([ "$campaign_n" != 1000 ] && echo " --campaign-n $campaign_n")$([ -n "$only_campaign" ] && echo " --only-campaign $only_campaign")$([ $firmware = 1 ] && [ $quick = 1 ] && echo ' --firmware')$([ $callgrind = 1 ] && echo ' --callgrind')\`"
  echo "at commit \`$commit\`."
  if [ "$quick" = 1 ] || [ "$campaign_n" != 1000 ] || [ -n "$only_campaign" ]; then
    echo
    echo "**Partial run.**$([ $quick = 1 ] && echo ' `--quick`: the optional items (firmware, callgrind) show their last report or are marked.')$([ "$campaign_n" != 1000 ] && echo " The campaigns ran $campaign_n runs each instead of the 1000 the README quotes (\`--campaign-n $campaign_n\`).") Sections not regenerated say so. Run \`bash scripts/results.sh\` for the full set."
  fi
  cat <<'EOF'

Every reproducible number that `README.md` and `BENCHMARKS.md` quote comes from a command
below; the timings do not (they are in `BENCHMARKS.md` with their date and machine). Each
block is the command's standard output verbatim, except the `wall time:` line (a timing),
which is removed; the exit code follows. `quadland` is `target/release/quadland`
(`cargo build --release -p quadland-sim`; `cargo run --release -p quadland-sim -- ARGS` is
the same). Runs and logs go to `out/` (the paths printed are relative to the repository).

The simulation is deterministic: a run depends only on (scenario, seed), a sweep's run i
only on (sweep seed, i), whatever the thread count or optimisation level. So
`crates/quadland-sim/tests/results_doc.rs` re-runs the single runs and the 100-run sweep
through the binary and checks that this file holds exactly their output (the long items are
checked for their command and the form of their output only).
EOF
} >"$tmp"

# --- the single runs ---------------------------------------------------------------------
run default-run "Default run (README; Fig. 6 scenario)" \
  "The README's main command: the default scenario \`fig6-oscillating\` at its seed 1." \
  run
run fig3-divergence "Fig. 3: constant-divergence baseline [1]" \
  "From 3 m on still ground (eq. 20), the constant-divergence controller." \
  run fig3-divergence
run fig3-proposed "Fig. 3: the proposed method on the same scenario" \
  "The same start, flown by the proposed controller." \
  run fig3-divergence --set controller=proposed
run fig4-adapt "Fig. 4: ground effect, adaptation on" \
  "Still ground, ground effect R = 0.4 m, ARC adaptation on." \
  run fig4-ground-effect
run fig4-no-adapt "Fig. 4: ground effect, adaptation off" \
  "The same with the adaptation switched off (it floats on the ground effect)." \
  run fig4-ground-effect --set lander.arc.adapt=false
run fig5-estimation "Fig. 5: platform estimation while hovering" \
  "Hover at 3 m, estimation only (no landing requested; exit 0 means it never touched the platform)." \
  run fig5-estimation
run fig6-oscillating "Fig. 6: landing on the oscillating platform" \
  "The Fig. 6 scenario by name (the same run as the default)." \
  run fig6-oscillating
run ship-heave "JONSWAP heave outside the single-sinusoid model (README, Known limitations)" \
  "JONSWAP heave H_s = 0.3 m, T_p = 7 s, which the UKF's one-sinusoid model (paper §V) does not describe." \
  run ship-heave

# --- the paper-style sweeps (fast) ---------------------------------------------------------
run sweep-fig6-100 "Sweep: 100 runs around Fig. 6 (checked by the test)" \
  "The Fig. 6 scenario with its [sweep] ranges (amplitude x0-4, frequency x1/3-5/3, sensor faults, accel bias, latency, dropouts, mass, rotor radius, control rate), 100 runs: small enough for the test to re-run." \
  sweep fig6-oscillating -n 100
run sweep-fig6-1000 "Sweep: 1000 runs around Fig. 6" \
  "The same ranges, 1000 runs (the README's paper-style sweep)." \
  sweep fig6-oscillating -n 1000

# --- size_of and allocation count (BENCHMARKS) ----------------------------------------------
echo "==> cargo test -p quadland --bench no_alloc" >&2
t0=$(date +%s)
cargo test -p quadland --bench no_alloc >"$logdir/no-alloc.txt" 2>"$logdir/no-alloc.err"
rc=$?
timed no-alloc $(($(date +%s) - t0))
[ "$rc" = 0 ] || { echo "no_alloc failed:" >&2; tail -20 "$logdir/no-alloc.err" >&2; status=1; }
section no-alloc "Footprint and allocations: size_of::<Lander<T>>(), 0 allocations" \
  "benches/no_alloc.rs (test profile; the type layout and the allocation count do not depend on the optimisation level): 10⁴ steps from \`Lander::new\` in each of three runs (hover; landing; landing with a go-around after a measurement loss) for f32 and f64, 6 × 10⁴ steps in all, every mode reached."
emit "cargo test -p quadland --bench no_alloc" "$logdir/no-alloc.txt" "$rc"

# --- the campaigns (long) --------------------------------------------------------------------
for c in proposed px4 divergence; do
  cmd="quadland sweep sea-campaign -n $campaign_n --controller $c"
  title="Campaign: sea-campaign, $campaign_n runs, controller $c"
  text="JONSWAP seas H_s 0.1-2 m, T_p 4-15 s, γ 1-7, with the sensor, vehicle and control-rate ranges of the scenario's [sweep]; scoreboard per deck-motion envelope."
  if [ -n "$only_campaign" ] && [ "$only_campaign" != "$c" ]; then
    skipped "campaign-$c" "$title" "$text" "$cmd" "\`--only-campaign $only_campaign\`"
  elif [ "$quick" = 1 ] && [ "$campaigns_asked" = 0 ] && [ -z "$only_campaign" ]; then
    skipped "campaign-$c" "$title" "$text" "$cmd" "\`--quick\`"
  else
    run "campaign-$c" "$title" "$text" sweep sea-campaign -n "$campaign_n" --controller "$c"
  fi
done

# --- ablations of the sea settings (long): the numbers the README's limitations quote -----------
# The proposed controller with one change each: the terminal descent off (the same relaxed
# trigger), and the core's defaults instead of the sea scenarios' settings. Run with the
# campaigns (same -n).
for a in no-terminal core-defaults; do
  case $a in
    no-terminal)
      sets=(--set lander.terminal_decel=0)
      text="The proposed campaign without the terminal descent (terminal_decel = 0; the trigger stays at the sea settings: the 15 cm σ test, no ẑ band): the whole landing flies on the UKF's deck prediction, and the contact speeds grow." ;;
    core-defaults)
      sets=(--set lander.flare_height=0.015 --set lander.flare_speed=0.03 --set lander.estimator.noise.platform_bandwidth=0 --set lander.terminal_decel=0 --set lander.trigger.sigma_sc_max=0.02 --set lander.trigger.window=1.0)
      text="The proposed campaign with the core's defaults instead of the sea settings: the lab's 1.5 cm flare at 3 cm/s, the paper's sinusoid (β = 0), no terminal descent, the 2 cm σ test and the ẑ band (±5 cm for 1 s)." ;;
  esac
  cmd="quadland sweep sea-campaign -n $campaign_n ${sets[*]}"
  title="Ablation: sea-campaign, $campaign_n runs, $a"
  if [ -n "$only_campaign" ] && [ "$only_campaign" != proposed ]; then
    skipped "ablation-$a" "$title" "$text" "$cmd" "\`--only-campaign $only_campaign\`"
  elif [ "$quick" = 1 ] && [ "$campaigns_asked" = 0 ] && [ -z "$only_campaign" ]; then
    skipped "ablation-$a" "$title" "$text" "$cmd" "\`--quick\`"
  else
    run "ablation-$a" "$title" "$text" sweep sea-campaign -n "$campaign_n" "${sets[@]}"
  fi
done

# --- firmware footprint (optional) ------------------------------------------------------------
fwrep=examples/firmware-cortex-m4/target/qemu-report
fwtext="The Cortex-M4F build (text, data, bss from the size tool) and its run under QEMU (stack high-water mark and the landing), from \`scripts/firmware-qemu.sh\`."
if [ "$firmware" = 1 ]; then
  echo "==> bash scripts/firmware-qemu.sh" >&2
  t0=$(date +%s)
  bash scripts/firmware-qemu.sh >"$logdir/firmware.raw" 2>"$logdir/firmware.err"
  rc=$?
  # The size tool prints the ELF's absolute path: make it relative to the repository.
  sed "s|$PWD/||g" "$logdir/firmware.raw" >"$logdir/firmware.out"
  timed firmware $(($(date +%s) - t0))
  [ "$rc" = 0 ] || status=1
  section firmware "Firmware footprint (Cortex-M4F, QEMU)" "$fwtext"
  emit "bash scripts/firmware-qemu.sh" "$logdir/firmware.out" "$rc"
elif [ -f "$fwrep/size.txt" ] && [ -f "$fwrep/target.txt" ]; then
  section firmware "Firmware footprint (Cortex-M4F, QEMU)" \
    "$fwtext Not re-run by this run: the last report in \`$fwrep/\` (written $(date -u -r "$fwrep/target.txt" +%Y-%m-%dT%H:%MZ)), its size.txt and target.txt. Pass \`--firmware\` to regenerate it."
  cat "$fwrep/size.txt" "$fwrep/target.txt" | sed "s|$PWD/||g" >"$logdir/firmware.txt"
  printf '```sh\n%s\n```\n\n```text\n' "bash scripts/firmware-qemu.sh" >>"$tmp" || wfail=1
  cat "$logdir/firmware.txt" >>"$tmp" || wfail=1
  printf '```\n' >>"$tmp" || wfail=1
else
  skipped firmware "Firmware footprint (Cortex-M4F, QEMU)" "$fwtext" \
    "bash scripts/firmware-qemu.sh" "no report found; pass \`--firmware\`"
fi

# --- callgrind instruction counts (optional) ----------------------------------------------------
cgtext="Instructions per \`Lander::step\` under callgrind (deterministic for a given compiler and commit; bench profile)."
if [ "$callgrind" = 1 ] && command -v valgrind >/dev/null 2>&1; then
  echo "==> bash benches/callgrind.sh" >&2
  t0=$(date +%s)
  bash benches/callgrind.sh >"$logdir/callgrind.txt" 2>"$logdir/callgrind.err"
  rc=$?
  timed callgrind $(($(date +%s) - t0))
  [ "$rc" = 0 ] || status=1
  section callgrind "Instructions per Lander::step (callgrind)" "$cgtext"
  emit "bash benches/callgrind.sh" "$logdir/callgrind.txt" "$rc"
else
  skipped callgrind "Instructions per Lander::step (callgrind)" "$cgtext" \
    "bash benches/callgrind.sh" "optional: pass \`--callgrind\`$(command -v valgrind >/dev/null 2>&1 || echo '; valgrind is not installed')"
fi

printf '\n<!-- end of scripts/results.sh output -->\n' >>"$tmp" || wfail=1
if [ "$wfail" = 1 ] || [ "$(tail -n 1 "$tmp")" != "<!-- end of scripts/results.sh output -->" ]; then
  echo "writing the document failed (disk full?); $doc left as it was" >&2
  exit 1
fi
if [ "$status" != 0 ]; then
  echo "some items failed (see above); $doc written anyway, with their exit codes" >&2
fi
mv "$tmp" "$doc"
trap - EXIT
timed total $(($(date +%s) - t_all))
echo "wrote $doc (timings: $timings)" >&2
exit $status
