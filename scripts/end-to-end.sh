#!/usr/bin/env bash
# Trains a task's end-to-end baseline (recipes/<task>/end-to-end.toml) at a multiple of its budget (the env
# steps the shipped paper-protocol chain used) and evaluates it the paper's way (4 trials x 500 episodes,
# fresh resets, evaluation seed 2024, which no training or selection used).
#   scripts/end-to-end.sh <task> [seed] [multiple]
# The run goes to runs/<task>-end-to-end-x<multiple>-<seed>/, its evaluation to
# results/<task>-end-to-end-x<multiple>-seed<seed>-eval2024.json; rerunning resumes from the checkpoints.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
task="${1:?usage: scripts/end-to-end.sh <task> [seed] [multiple]}"
seed="${2:-1}"
multiple="${3:-1}"
budget="$(sed -n 's/^max_env_steps = \([0-9]*\)$/\1/p' "$root/recipes/$task/end-to-end.toml")"
[[ -n "$budget" ]] || { echo "no max_env_steps in recipes/$task/end-to-end.toml" >&2; exit 2; }
out="$root/runs/$task-end-to-end-x$multiple-$seed"
resume=()
[[ -f "$out/run.json" ]] && resume=(--resume)
"$root/skillchain" train "$task" --recipe end-to-end --seed "$seed" --out "$out" \
  --max-steps "$((budget * multiple))" "${resume[@]}"
mkdir -p "$root/results"
"$root/skillchain" eval "$task" --policies "$out" --trials 4 --episodes 500 --seed 2024 --json \
  > "$root/results/$task-end-to-end-x$multiple-seed$seed-eval2024.json.tmp"
mv "$root/results/$task-end-to-end-x$multiple-seed$seed-eval2024.json.tmp" \
  "$root/results/$task-end-to-end-x$multiple-seed$seed-eval2024.json"
