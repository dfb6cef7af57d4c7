task: one_fridge_table_in
description: One fridge on a table, a second table; put a food item from a table into the fridge.
scene:
  tables: 2
  fridge_tables: [1]
  foods_per_fridge: [0, 1]
  foods_per_table: [1, 2]
goal:
  kind: in
  start: table
  target: any_fridge
