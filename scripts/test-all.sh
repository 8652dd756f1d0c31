#!/usr/bin/env bash
# Runs every test of quadland from a fresh clone, installing what it needs.
#
#   bash scripts/test-all.sh          # every test (what CI runs)
#   bash scripts/test-all.sh --long   # and then the long randomized runs (scripts/test-long.sh)
#
# Installs (only when missing): the rustup target thumbv7em-none-eabihf, rustfmt and clippy,
# qemu-system-arm and gcc-arm-none-eabi (apt), a Python venv in .venv with maturin and the test packages of
# requirements-dev.txt. Then: fmt, clippy, cargo test (workspace, including the C header's
# freshness), the no_std gate, the benches in criterion's test mode, the Python wheel
# (maturin) + pytest + stubtest, the C ABI from C on the host (scripts/c-host.sh) and on a
# Cortex-M4F under QEMU (scripts/firmware-c-qemu.sh), and the Rust Cortex-M4 firmware under
# QEMU (with its link-time no-panic proof).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
long=0
case "${1:-}" in
  "") ;;
  --long) long=1 ;;
  *) echo "usage: bash scripts/test-all.sh [--long]" >&2; exit 2 ;;
esac

# Each step's wall time goes to a table printed at the end, with the five slowest test
# targets of `cargo test` (stable libtest reports time per target, not per test).
# A fresh clone gains nothing from incremental compilation, and its caches are the largest
# part of target/ (CI once ran out of disk); set CARGO_INCREMENTAL=1 to keep them.
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"

logdir="$root/target/test-all"
mkdir -p "$logdir"
: >"$logdir/steps.txt"
current="" started=$SECONDS
step() {
  finish_step
  current="$*" started=$SECONDS
  printf '\n==> %s\n' "$*"
}
finish_step() {
  if [ -n "$current" ]; then
    printf '%6d s  %s\n' $((SECONDS - started)) "$current" >>"$logdir/steps.txt"
  fi
}

step "toolchain: rustfmt, clippy, thumbv7em-none-eabihf"
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf

step "python venv (.venv) with requirements-dev.txt"
if [ ! -x .venv/bin/python ]; then python3 -m venv .venv; fi
if ! .venv/bin/python -m pip install -q -r requirements-dev.txt; then
  echo "pip install failed" >&2; exit 1
fi
export PATH="$root/.venv/bin:$PATH"
export VIRTUAL_ENV="$root/.venv"
export PYO3_PYTHON="$root/.venv/bin/python"

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy --workspace --all-targets -- -D warnings"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test --workspace --all-targets (unit, integration, and the benches once in criterion's test mode)"
cargo test --workspace --all-targets 2>&1 | tee "$logdir/cargo-test.log"

step "cargo test --workspace --doc"
cargo test --workspace --doc

step "no_std gate: quadland-core for thumbv7em-none-eabihf (built alone, no feature unification)"
cargo build -p quadland-core --no-default-features --target thumbv7em-none-eabihf

if [ -d crates/quadland-py/python ] && [ -f crates/quadland-py/pyproject.toml ]; then
  step "python: build the abi3 wheel with maturin and install it"
  rm -rf target/wheels
  maturin build --release -m crates/quadland-py/Cargo.toml -o target/wheels
  python -m pip install -q --force-reinstall --no-deps target/wheels/*.whl
  step "pytest"
  (cd crates/quadland-py && python -m pytest -q tests)
  step "stubtest: the .pyi stubs against the compiled module"
  python -m mypy.stubtest quadland --allowlist crates/quadland-py/stubtest-allowlist.txt
fi

step "C ABI: include/quadland.h from C and C++, the host C test against the Rust API bit for bit"
bash scripts/c-host.sh

step "C ABI on a Cortex-M4F: the C firmware (gcc-arm-none-eabi) under QEMU, bit for bit with the Rust API"
bash scripts/firmware-c-qemu.sh

if [ -x scripts/firmware-qemu.sh ]; then
  step "firmware: Lander<f32> on a Cortex-M4 under QEMU"
  bash scripts/firmware-qemu.sh
fi

if [ "$long" = 1 ]; then
  step "long randomized runs (10^6 generator cases, 4.2·10^5 fuzz cases)"
  bash scripts/test-long.sh
fi

finish_step
current=""
printf '\n==> time per step\n'
cat "$logdir/steps.txt"
printf '%6d s  total\n' "$SECONDS"
printf '\n==> the five slowest test targets of cargo test --workspace --all-targets\n'
awk '/^     Running /{name=($2=="unittests")?$3:$2; bin=$NF; gsub(/[()]/,"",bin); n=split(bin,a,"/"); b=a[n]; sub(/-[0-9a-f]+$/,"",b); name=b " (" name ")"} /^test result:/{for(i=1;i<=NF;i++) if($i=="in"){t=$(i+1); sub(/s$/,"",t); printf "%9.2f s  %s\n", t, name}}' \
  "$logdir/cargo-test.log" | sort -rn | head -5
step "all checks passed"
