#!/usr/bin/env bash
# What logging costs: `quadland run fig5-estimation --set duration=300` (300 s simulated at
# 100 Hz control) without a log, with the default log (protobuf, 3-D scene, LZ4) and with
# a JSON log, interleaved (A B C A B C …) so that a change of machine speed hits all three;
# prints each run's `wall time`, the medians, the ratios to the unlogged run and the file
# sizes per simulated second.
#
#   bash scripts/log-cost.sh [RUNS]     # default 11 runs of each
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-11}"
cargo build --release -q -p quadland-sim
bin=target/release/quadland
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
args=(run fig5-estimation --set duration=300)
wall() { "$bin" "${args[@]}" "$@" | awk '/^wall time:/ {print $3}'; }
: >"$dir/none"; : >"$dir/pb"; : >"$dir/json"
for _ in $(seq "$runs"); do
  wall --no-log >>"$dir/none"
  wall --log "$dir/pb.mcap" >>"$dir/pb"
  wall --log "$dir/json.mcap" --log-format json >>"$dir/json"
done
median() { sort -n "$1" | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
n=$(median "$dir/none"); p=$(median "$dir/pb"); j=$(median "$dir/json")
for k in none pb json; do echo "$k: $(tr '\n' ' ' <"$dir/$k")"; done
echo "median wall time: no log $n s, protobuf log $p s, JSON log $j s"
awk -v n="$n" -v p="$p" -v j="$j" 'BEGIN {printf "logging cost: protobuf %.2fx, JSON %.2fx the unlogged run\n", p/n, j/n}'
for f in pb json; do
  size=$(stat -c %s "$dir/$f.mcap")
  awk -v s="$size" -v f="$f" 'BEGIN {printf "%s log: %d B, %.1f kB per simulated second\n", f, s, s/300/1000}'
done
