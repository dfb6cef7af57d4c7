task: two_fridge_in_real
description: >
  two_fridge_in with real PartNet-Mobility fridges (../shared/partnet_mobility by default; point
  assets.fridges.root at a full PartNet-Mobility download for more): a mini fridge on the first table
  and a full-size fridge on the floor beside the tables; move a food item from one fridge into the other.
assets:
  fridges: {root: ../shared/partnet_mobility}
scene:
  tables: 2
  fridge_tables: [1]
  floor_fridges: 1
  foods_per_fridge: [1, 2]
  foods_per_table: [0, 1]
goal:
  kind: in
  start: fridge
  target: other_fridge
