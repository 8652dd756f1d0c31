#!/usr/bin/env bash
# Builds the Cortex-M4F firmware (examples/firmware-cortex-m4), proves at link time that no
# panic path is reachable, runs it under QEMU (mps2-an386, semihosting), runs the same
# scenario on the host (f32, same code) and checks that the two agree.
#
#   bash scripts/firmware-qemu.sh
#
# Installs qemu-system-arm (apt) and the rustup target thumbv7em-none-eabihf when missing.
# Exit status 0 only when: the no-panic link succeeded, QEMU ran to the end, host and target
# agree within the tolerances below, and the landing succeeded (Off, impact relative speed
# <= 0.1 m/s). QUADLAND_FW_ALLOW_HARD_LANDING=1 reports a failed landing without failing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
fw="$root/examples/firmware-cortex-m4"
out="${QUADLAND_FW_OUT:-$fw/target/qemu-report}"
mkdir -p "$out"

say() { printf '\n==> %s\n' "$*"; }
status=0

if ! command -v qemu-system-arm >/dev/null 2>&1; then
  # Installation chatter goes to stderr: stdout is the report (scripts/results.sh quotes it).
  say "installing qemu-system-arm (apt)" >&2
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq qemu-system-arm; } >&2
fi
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf >&2
command -v python3 >/dev/null || { echo "python3 is needed for the comparison" >&2; exit 1; }

cd "$fw"
elf="$fw/target/thumbv7em-none-eabihf/release/quadland-firmware"

say "firmware build (release, LTO, panic handler = undefined symbol: the no-panic proof)"
proof=ok
if ! cargo build --release 2>"$out/build.log"; then
  if grep -q quadland_panic_path_reachable "$out/build.log"; then
    proof=FAILED
    echo "NO-PANIC PROOF FAILED: a panic path is reachable (see $out/build.log);" >&2
    echo "rebuilding with --features panic-loop to run anyway" >&2
    status=1
    cargo build --release --features panic-loop
  else
    cat "$out/build.log" >&2
    exit 1
  fi
fi
echo "no-panic link proof: $proof"

say "footprint"
if command -v arm-none-eabi-size >/dev/null 2>&1; then
  arm-none-eabi-size "$elf" | tee "$out/size.txt"
elif command -v llvm-size >/dev/null 2>&1; then
  llvm-size "$elf" | tee "$out/size.txt"
else
  echo "(no size tool: install binutils-arm-none-eabi or llvm)" | tee "$out/size.txt"
fi

say "QEMU mps2-an386 (Cortex-M4F), semihosting"
set +e
timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
  -semihosting-config enable=on,target=native -kernel "$elf" >"$out/target.txt" 2>"$out/qemu.err"
qemu_rc=$?
set -e
cat "$out/target.txt"
echo "QEMU exit code: $qemu_rc"
if ! grep -q '^RESULT:' "$out/target.txt"; then
  echo "QEMU did not finish the scenario (rc $qemu_rc)" >&2
  cat "$out/qemu.err" >&2
  exit 1
fi

say "host twin (same scenario, same code, f32)"
host=$(rustc -vV | sed -n 's/^host: //p')
set +e
cargo run -q --release --target "$host" >"$out/host.txt"
host_rc=$?
set -e
cat "$out/host.txt"
echo "host exit code: $host_rc"

say "agreement"
set +e
python3 - "$out/target.txt" "$out/host.txt" <<'PY'
import struct, sys

def parse(path):
    vals = {}
    for line in open(path):
        if "=" not in line or line.startswith("quadland:"):
            continue
        k, v = line.strip().split("=", 1)
        parts = v.split()
        if len(parts) == 2 and parts[1].startswith("0x"):
            vals[k] = ("f32", struct.unpack(">f", bytes.fromhex(parts[1][2:]))[0], parts[1])
        else:
            vals[k] = ("raw", v, v)
    return vals

t, h = parse(sys.argv[1]), parse(sys.argv[2])
dt = 0.01  # control period of the scenario
# Tolerances (see examples/firmware-cortex-m4/README.md): discrete outcomes exactly; event
# times to one control period; speeds to 1 mm/s; distances to 1 mm.
tol = {
    "trigger_time_s": dt, "landing_duration_s": dt, "impact_time_s": dt,
    "planned_duration_s": 1e-3, "impact_speed_mps": 1e-3, "min_clearance_m": 1e-3,
    "abort_min_clearance_m": 1e-3,
}
exact = ["landed", "final_mode", "attempts", "contacts", "go_arounds", "step_errors"]
ok, identical = True, True
for k in exact:
    same = t.get(k, ("", None))[1] == h.get(k, ("", None))[1]
    ok &= same
    print(f"{k:24} target={t.get(k, ('', '?'))[1]:>12} host={h.get(k, ('', '?'))[1]:>12} {'ok' if same else 'DIFFERENT'}")
for k, tl in tol.items():
    a, b = t[k][1], h[k][1]
    d = abs(a - b) if a != b else 0.0
    good = d <= tl or (a == b)
    identical &= t[k][2] == h[k][2]
    ok &= good
    print(f"{k:24} target={a:12.6f} host={b:12.6f} |diff|={d:.3g} (tol {tl:g}) {'ok' if good else 'OUT OF TOLERANCE'}")
for k in ("steps", "final_time_s", "thrust_checksum"):
    identical &= t.get(k, ("", None))[2] == h.get(k, ("", None))[2]
print("bit-identical trajectory (all floats incl. the thrust checksum):", "yes" if identical else "no")
print("AGREEMENT:", "PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
agree_rc=$?
set -e
[ "$agree_rc" = 0 ] || status=1

landed=$(sed -n 's/^landed=//p' "$out/target.txt")
if [ "$landed" != 1 ]; then
  if [ "${QUADLAND_FW_ALLOW_HARD_LANDING:-0}" = 1 ]; then
    echo "landing FAILED on target (allowed by QUADLAND_FW_ALLOW_HARD_LANDING=1)"
  else
    echo "landing FAILED on target (impact speed / mode above)" >&2
    status=1
  fi
fi
echo
echo "firmware-qemu: proof=$proof qemu_rc=$qemu_rc agreement=$([ $agree_rc = 0 ] && echo ok || echo FAIL) landed=$landed -> exit $status"
exit $status
