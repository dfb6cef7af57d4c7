task: one_fridge_table_pick
description: One fridge on a table, a second table; pick up a food item that starts in the fridge.
scene:
  tables: 2
  fridge_tables: [1]
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: holding
  start: fridge
