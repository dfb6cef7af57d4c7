task: two_fridge_pick_stapler
description: >
  two_fridge_pick with staplers instead of food: a category the training problems never show
  (the paper's unseen-category split).
assets:
  movable: stapler
  foods: {split: unseen_category}
scene:
  tables: 2
  fridge_tables: [1, 2]
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: holding
  start: fridge
