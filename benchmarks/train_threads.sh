#!/usr/bin/env bash
# Training env steps/s of one stage at sac.threads 1 and 2 (env step after the update, and beside it),
# alternating, in one run on one machine: ratios are what count (benchmarks/RESULTS.md).
# usage: benchmarks/train_threads.sh [ROUNDS] [STEPS] > benchmarks/train_threads.jsonl
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-2}
steps=${2:-600}
bin=target/release/skillchain
[ -x "$bin" ] || cargo build --release -q -p skillchain-cli
for round in $(seq 1 "$rounds"); do
  for stage in "door reach" "nut-round assemble"; do
    set -- $stage
    for variant in "--threads 1" "--threads 2 --no-overlap" "--threads 2"; do
      # shellcheck disable=SC2086
      r=$("$bin" bench train --task "$1" --stage "$2" --steps "$steps" $variant --json 2>/dev/null)
      echo "{\"round\": $round, ${r#\{}"
    done
  done
done
