#!/usr/bin/env bash
# The PIGINet experiments behind the defaults of training/piginet.yaml (training/README.md, "What the
# defaults are measured against"). Each run writes outputs/experiments/NAME/piginet.pt with its model card;
# the card's validation table is the result. About 70 minutes on the 2-core CPU.
set -euo pipefail
cd "$(dirname "$0")/.."
PIGI=${PIGI:-.venv/bin/pigi}
# These ran before the cost head (issue 31): it is off here, and budget 0s are not trained on unless a run
# says so, as the defaults were then, so that the table reproduces.
PINNED=(--set model.cost_head=false --set training.train_on_doubtful=false)
run() { "$PIGI" train training/piginet.yaml --set "out=outputs/experiments/$1/piginet.pt" "${PINNED[@]}" "${@:2}"; }

# The defaults before commit 024f4fe: IsJoint/IsSpaceOf initial tokens kept, budget 0s trained on.
OLD_DROPS="model.dropped_predicates=[BConf,Containable,Door,Food,Fridge,Graspable,Pose,Position,Space,Stackable,Supported,Table]"
BEFORE=(--set "$OLD_DROPS" --set training.train_on_doubtful=true)

run before "${BEFORE[@]}"                                         # the shipped models of 1e804f1
run tokens48 "${BEFORE[@]}" --set model.max_tokens=48              # nothing cut
run parents_dropped --set training.train_on_doubtful=true          # IsJoint/IsSpaceOf left out
run parents_dropped_tokens40 --set training.train_on_doubtful=true --set model.max_tokens=40
run defaults                                                       # and budget 0s not trained on
run pick_before "${BEFORE[@]}" --set "datasets=[datasets/two_fridge_pick/train]"
run pick_parents_dropped --set training.train_on_doubtful=true --set "datasets=[datasets/two_fridge_pick/train]"
