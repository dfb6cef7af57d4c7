task: one_fridge_table_in_real
description: >
  one_fridge_table_in with real PartNet-Mobility mini fridges (../shared/partnet_mobility by default;
  point assets.fridges.root at a full PartNet-Mobility download for more): one fridge on a table, a
  second table; put a food item from a table into the fridge.
assets:
  fridges: {root: ../shared/partnet_mobility}
scene:
  tables: 2
  fridge_tables: [1]
  foods_per_fridge: [0, 1]
  foods_per_table: [1, 2]
goal:
  kind: in
  start: table
  target: any_fridge
