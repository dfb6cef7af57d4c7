#!/usr/bin/env bash
# Train the shipped PIGINet models (training/README.md): one per task and PIGI-all on the four tasks'
# training sets. Each writes checkpoints/NAME/piginet.pt with its model card (.md) and curves (.png).
set -euo pipefail
cd "$(dirname "$0")/.."
PIGI=${PIGI:-.venv/bin/pigi}
train() { "$PIGI" train training/piginet.yaml --set "datasets=[$1]" --set "out=checkpoints/$2/piginet.pt" "${@:3}"; }

for task in two_fridge_pick one_fridge_table_pick two_fridge_in one_fridge_table_in; do
  train "datasets/$task/train" "$task"
done
train datasets/two_fridge_pick/train,datasets/one_fridge_table_pick/train,datasets/two_fridge_in/train,datasets/one_fridge_table_in/train all
