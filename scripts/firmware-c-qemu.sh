#!/usr/bin/env bash
# The C ABI on a Cortex-M4F: builds libquadland_ffi.a for thumbv7em-none-eabihf (release,
# no_std), compiles examples/firmware-c-cortex-m4 (startup, vector table, semihosting, the
# landing of crates/quadland-ffi/c/flight.h) with Debian's gcc-arm-none-eabi against it, runs
# it under qemu-system-arm -machine mps2-an386, and requires its trace (mode and thrust bits
# of every step, the mode changes, the contact) to equal the Rust API's on the host
# (examples/c_twin.rs) byte for byte, and the landing to be soft. QEMU runs with
# -icount shift=0 (one instruction per nanosecond of virtual time), so the firmware's
# SysTick counts give the instructions per quadland_lander_step, by mode.
#
#   bash scripts/firmware-c-qemu.sh
#
# Installs gcc-arm-none-eabi and qemu-system-arm (apt) and the rustup target when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
fw=examples/firmware-c-cortex-m4
out=target/firmware-c
mkdir -p "$out"

need=()
command -v arm-none-eabi-gcc >/dev/null 2>&1 || need+=(gcc-arm-none-eabi)
command -v qemu-system-arm >/dev/null 2>&1 || need+=(qemu-system-arm)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing ${need[*]} (apt)" >&2
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"; } >&2
fi
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf >&2

# Fat LTO and one codegen unit, as the Rust firmware: the core's constants fold into f32
# code only when it is inlined across crates. QUADLAND_C_FEATURES adds the library's
# features (e.g. `small-code`, to measure its size against its instructions).
CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
  cargo build -q --release -p quadland-ffi --target thumbv7em-none-eabihf --no-default-features \
  ${QUADLAND_C_FEATURES:+--features "$QUADLAND_C_FEATURES"}
lib=target/thumbv7em-none-eabihf/release/libquadland_ffi.a
elf="$out/quadland-c-firmware.elf"
arm-none-eabi-gcc -std=c11 -O2 -Wall -Wextra -Werror -ffp-contract=off \
  -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffunction-sections -fdata-sections \
  -nostdlib -Iinclude -Icrates/quadland-ffi/c -T "$fw/link.ld" "$fw/startup.c" "$fw/main.c" \
  "$lib" -lgcc -Wl,--gc-sections -Wl,-z,noexecstack -o "$elf"
arm-none-eabi-size "$elf" | tee "$out/size.txt"

# Semihosting output arrives on QEMU's stderr.
set +e
timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 \
  -semihosting-config enable=on,target=native -kernel "$elf" >"$out/qemu.out" 2>"$out/target.txt"
rc=$?
set -e
grep -E '^(change|contact|no contact|stack_high_water|instructions_|RESULT|FAULT|init|step)' "$out/target.txt" || true
echo "QEMU exit code: $rc"

cargo build -q -p quadland-ffi --example c_twin
target/debug/examples/c_twin >"$out/rust.txt" 2>/dev/null || true
grep -v -E '^(stack_high_water|instructions_|RESULT)' "$out/target.txt" >"$out/trace.txt" || true
if ! cmp -s "$out/trace.txt" "$out/rust.txt"; then
  echo "the Cortex-M4F trace differs from the Rust API's on the host:" >&2
  diff "$out/trace.txt" "$out/rust.txt" | head -20 >&2
  exit 1
fi
echo "Cortex-M4F (C, QEMU) and the Rust API on the host agree bit for bit over $(grep -c '^[0-9]' "$out/trace.txt") steps"
if [ "$rc" != 0 ] || ! grep -q '^RESULT: PASS' "$out/target.txt"; then
  echo "the C firmware did not land softly (QEMU exit $rc)" >&2
  exit 1
fi
