task: two_fridge_pick
description: Two tables with a fridge each (the paper's two_table_pick); pick up a food item in a fridge.
scene:
  tables: 2
  fridge_tables: [1, 2]
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: holding
  start: fridge
