#!/usr/bin/env bash
# The paper's ablations (its Figure 5; issue 30): PIGINet trained on two_fridge_in/train with one input
# taken away at a time, and the full model trained the same way as their reference (the shipped
# two_fridge_in model has the cost head and another recipe). Each writes checkpoints/ablations/NAME/piginet.pt
# with its model card; `pigi eval eval/ablations.yaml` scores them on the test sets. About an hour on the
# 2-core CPU. A model whose
# checkpoint and card are there is kept (FORCE=1 retrains it; training is deterministic), so the script can
# be stopped and started again.
set -euo pipefail
cd "$(dirname "$0")/.."
PIGI=${PIGI:-.venv/bin/pigi}
DATASET=${DATASET:-datasets/two_fridge_in/train}
run() {
  if [ -z "${FORCE:-}" ] && [ -f "checkpoints/ablations/$1/piginet.pt" ] && [ -f "checkpoints/ablations/$1/piginet.md" ]; then
    echo "checkpoints/ablations/$1: trained already (FORCE=1 retrains)"; return
  fi
  # As the ablation models were trained (before the cost head, budget 0s left out), so that they reproduce.
  "$PIGI" train training/piginet.yaml --set "datasets=[$DATASET]" --set "out=checkpoints/ablations/$1/piginet.pt" \
    --set model.cost_head=false --set training.train_on_doubtful=false "${@:2}"
}

run full                                                        # every input: the reference (same recipe)
run no_images  --set model.objects=name                         # objects by their names only, no crops
run no_values  --set model.values=none                          # no continuous values (poses, angles)
run no_images_no_values --set model.objects=name --set model.values=none
run no_init    --set model.init=false                           # no initial-state literals
run onehot_words --set model.text=onehot                        # one-hot words instead of the text encoder
