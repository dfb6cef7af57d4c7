task: one_fridge_table_in_stapler
description: >
  one_fridge_table_in with staplers instead of food: a category the training problems never show
  (the paper's unseen-category split).
assets:
  movable: stapler
  foods: {split: unseen_category}
scene:
  tables: 2
  fridge_tables: [1]
  foods_per_fridge: [0, 1]
  foods_per_table: [1, 2]
goal:
  kind: in
  start: table
  target: any_fridge
