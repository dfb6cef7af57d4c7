#!/usr/bin/env bash
# Generate every committed dataset (README: training/README.md). Each line resumes where an earlier run
# stopped, so this script can be killed and started again at any time. WORKERS defaults to one per core;
# BACKEND=ray (and ADDRESS=host:port) runs it on a Ray cluster. Seeds: training problems 0..N-1, test
# problems from 100000, so that no test scene is a training scene.
#
# `bash training/datasets.sh --relabel` labels every committed dataset DIR again with the code here, in its
# recorded scenes (`--scenes DIR`: the same scenes and skeletons on any machine, so only what the code
# decides can change), into DIR_relabel; `pigi dataset diff DIR DIR_relabel` then says which labels changed
# (training/README.md, "Relabelling").
set -euo pipefail
cd "$(dirname "$0")/.."
PIGI=${PIGI:-.venv/bin/pigi}
OPTS=(--backend "${BACKEND:-local}")
[ -n "${WORKERS:-}" ] && OPTS+=(--workers "$WORKERS")
[ -n "${ADDRESS:-}" ] && OPTS+=(--address "$ADDRESS")
RELABEL=0
case "${1:-}" in
  "") ;;
  --relabel) RELABEL=1 ;;
  *) echo "usage: bash training/datasets.sh [--relabel]" >&2; exit 2 ;;
esac
# A set that was labelled in recorded scenes (its dataset.json names their digest, `scenes`: a relabelling that
# replaced its original) is resumed in its own scenes, which is the identity it was made with.
own_scenes() { [ -f "$1/dataset.json" ] && grep -q '"scenes"' "$1/dataset.json"; }
gen() {
  if [ "$RELABEL" = 1 ]; then
    "$PIGI" generate "$1" -n "$2" --seed "$3" --scenes "$4" --out "$4_relabel" "${OPTS[@]}"
  elif own_scenes "$4"; then
    "$PIGI" generate "$1" -n "$2" --seed "$3" --scenes "$4" --out "$4" "${OPTS[@]}"
  else
    "$PIGI" generate "$1" -n "$2" --seed "$3" --out "$4" "${OPTS[@]}"
  fi
}

# The authors' first-solution labels on the first 50 training problems, for the label-noise figure
# (`pigi dataset stats datasets/TASK/train_solutions --against datasets/TASK/train`): in the training set's
# own scenes (`--scenes`), since another machine can settle a seed into another scene.
gen_solutions() {
  local out=$2
  [ "$RELABEL" = 1 ] && out=${2}_relabel
  "$PIGI" generate "$1" -n 50 --seed 0 --labels solutions --scenes "$3" --out "$out" "${OPTS[@]}"
}

# Training sets: the training instances.
gen tasks/two_fridge_pick.yaml       150 0 datasets/two_fridge_pick/train
gen tasks/one_fridge_table_pick.yaml 150 0 datasets/one_fridge_table_pick/train
gen tasks/two_fridge_in.yaml         300 0 datasets/two_fridge_in/train
gen_solutions tasks/two_fridge_in.yaml datasets/two_fridge_in/train_solutions datasets/two_fridge_in/train
gen tasks/one_fridge_table_in.yaml   300 0 datasets/one_fridge_table_in/train
gen_solutions tasks/one_fridge_table_in.yaml datasets/one_fridge_table_in/train_solutions datasets/one_fridge_table_in/train

# Test sets: the same instances, held-out instances, an unseen category (staplers), real fridges.
for task in two_fridge_pick one_fridge_table_pick two_fridge_in one_fridge_table_in; do
  gen "tasks/$task.yaml"         50 100000 "datasets/$task/test"
  gen "tasks/${task}_heldout.yaml" 50 100000 "datasets/$task/test_heldout"
  gen "tasks/${task}_stapler.yaml" 50 100000 "datasets/$task/test_stapler"
done
gen tasks/two_fridge_in_real.yaml       50 100000 datasets/two_fridge_in/test_real
gen tasks/one_fridge_table_in_real.yaml 50 100000 datasets/one_fridge_table_in/test_real
