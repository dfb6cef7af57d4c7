# PIGINet on one task's training set (training/README.md). Override any field with --set, e.g.
#   pigi train training/piginet.yaml --set datasets=[datasets/two_fridge_in/train] \
#     --set out=checkpoints/two_fridge_in/piginet.pt
datasets: [datasets/two_fridge_in/train]
out: checkpoints/two_fridge_in/piginet.pt
model:
  width: 128
  layers: 3
  heads: 4
  feedforward: 256
  dropout: 0.1
  max_tokens: 32
  objects: both        # image | name | both
  values: all          # all | none | no_poses | no_angles
  text: pretrained     # pretrained | onehot
  init: true
  readout: last_action # last_action | first (the paper's first position)
  places: true         # crops' places in the picture
  parents: true        # parts carry their fridge's identity
  cost_head: true      # also predict the log binder samples of refining each skeleton (the planner's cost)
training:
  epochs: 30
  batch: 64
  learning_rate: 0.0003
  weight_decay: 0.01
  patience: 5
  seed: 0
  validation: 0.1
  views: 4
  threads: 2
  train_on_doubtful: true   # the 0 labels refinement gave up on for budget: failures to the planner too
  cost_weight: 0.25         # BCE + cost_weight * squared error of the log cost
