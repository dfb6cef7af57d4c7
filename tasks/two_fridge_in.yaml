task: two_fridge_in
description: Two tables with a fridge each; move a food item from one fridge into the other.
scene:
  tables: 2
  fridge_tables: [1, 2]
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: in
  start: fridge
  target: other_fridge
