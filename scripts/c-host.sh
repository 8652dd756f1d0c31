#!/usr/bin/env bash
# The C ABI (crates/quadland-ffi, include/quadland.h) from C on this host:
#   1. builds the static library libquadland_ffi.a;
#   2. compiles crates/quadland-ffi/c/host_test.c with the system C compiler (C11, -Wall
#      -Wextra -Werror -pedantic, no FP contraction) and the header once as C++17 (what a
#      PX4 or ArduPilot module includes);
#   3. runs it: the bad-input checks (NULL, misaligned, uninitialised, invalid
#      configurations, NaN/Inf, dt <= 0, each returning its code and changing nothing),
#      then a landing on the plant of c/plant.h;
#   4. runs the same landing through the Rust API (examples/c_twin.rs) and requires the two
#      traces (mode and thrust bits of every step, the contact) to be identical.
# The header's freshness is checked by `cargo test -p quadland-ffi --test header`.
#
#   bash scripts/c-host.sh        # CC=clang bash scripts/c-host.sh for another compiler
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/c-host
mkdir -p "$out"
cc=${CC:-cc}
cxx=${CXX:-c++}

cargo build -q -p quadland-ffi --lib
cargo build -q -p quadland-ffi --example c_twin
lib=target/debug/libquadland_ffi.a

"$cc" -std=c11 -O2 -Wall -Wextra -Werror -pedantic -ffp-contract=off \
  -Iinclude -Icrates/quadland-ffi/c crates/quadland-ffi/c/host_test.c "$lib" \
  -lm -lpthread -ldl -o "$out/host_test"
if command -v "$cxx" >/dev/null 2>&1; then
  printf '#include "quadland.h"\nint main() { QuadlandConfig c = quadland_config_default(); return c.max_attempts == 0; }\n' \
    | "$cxx" -std=c++17 -Wall -Wextra -Werror -Iinclude -x c++ - -c -o "$out/cxx_header.o"
  echo "include/quadland.h compiles as C++17 ($cxx)"
fi

status=0
"$out/host_test" >"$out/c.txt" 2>"$out/c.err" || status=$?
cat "$out/c.err"
target/debug/examples/c_twin >"$out/rust.txt" || true
grep -E '^(change|contact|no contact)' "$out/c.txt" || true
if ! cmp -s "$out/c.txt" "$out/rust.txt"; then
  echo "the C ABI's trace differs from the Rust API's:" >&2
  diff "$out/c.txt" "$out/rust.txt" | head -20 >&2
  exit 1
fi
echo "C ABI and Rust API agree bit for bit over $(grep -c '^[0-9]' "$out/c.txt") steps"
if [ "$status" != 0 ]; then
  echo "host_test failed (exit $status)" >&2
  exit 1
fi
