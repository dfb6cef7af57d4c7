task: two_fridge_in_heldout
description: >
  two_fridge_in on held-out instances: fridges and foods the training problems never show
  (the catalog's heldout split); the generalisation split of unseen objects.
assets:
  fridges: {split: heldout}
  foods: {split: heldout}
scene:
  tables: 2
  fridge_tables: [1, 2]
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: in
  start: fridge
  target: other_fridge
