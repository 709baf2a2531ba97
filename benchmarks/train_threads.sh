#!/usr/bin/env bash
# Thread scaling of one training run (issue: two cores for one run): alternating rounds of
# `skillchain bench train --threads 1` and `--threads 2` on door reach and nut-round assemble, one JSON
# line per run. Run it with nothing else on the machine.
#   benchmarks/train_threads.sh [rounds] [steps] > benchmarks/train_threads.jsonl
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds="${1:-4}"
steps="${2:-1000}"
"$root/skillchain" --help > /dev/null
for round in $(seq "$rounds"); do
  for stage in "door reach" "nut-round assemble"; do
    set -- $stage
    for threads in 1 2; do
      "$root/target/release/skillchain" bench train --task "$1" --stage "$2" --steps "$steps" --threads "$threads" --json \
        | sed "s/^{/{\"round\":$round,/"
    done
  done
done
