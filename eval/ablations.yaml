# The paper's Figure 5: classification (and replayed planning time) on two_fridge_in's test sets of
# PIGINet trained without an input each (training/ablations.sh) against the full model.
name: ablations
description: >
  PIGINet trained on two_fridge_in/train with an input taken away (images, values, both, initial
  literals; one-hot words instead of the text encoder) against the full model trained the same way
  (checkpoints/ablations/full), on two_fridge_in's four test sets: AUROC on all and on the certain
  labels, and the replayed planning time of each ranking.
mode: replay
sets: [two_fridge_in, two_fridge_in_heldout, two_fridge_in_stapler, two_fridge_in_real]
planners:
  - baseline
  - {name: full, planner: pigi, checkpoint: checkpoints/ablations/full/piginet.pt}
  - {name: no_images, planner: pigi, checkpoint: checkpoints/ablations/no_images/piginet.pt}
  - {name: no_values, planner: pigi, checkpoint: checkpoints/ablations/no_values/piginet.pt}
  - {name: no_images_no_values, planner: pigi, checkpoint: checkpoints/ablations/no_images_no_values/piginet.pt}
  - {name: no_init, planner: pigi, checkpoint: checkpoints/ablations/no_init/piginet.pt}
  - {name: onehot_words, planner: pigi, checkpoint: checkpoints/ablations/onehot_words/piginet.pt}
  - oracle
