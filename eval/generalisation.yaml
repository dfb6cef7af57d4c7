# The paper's Figure 4: held-out food and fridge instances, staplers (a category never trained on) and
# real PartNet-Mobility fridges, planned live; task models and PIGI-all; 20 problems per set.
name: generalisation
description: >
  Live planning on the generalisation splits: held-out instances, staplers, real fridges. Baseline, PIGI
  (the task's model), PIGI-all and the Oracle, today's refinement.
mode: live
sets: [two_fridge_pick_heldout, one_fridge_table_pick_heldout, two_fridge_in_heldout, one_fridge_table_in_heldout,
       two_fridge_pick_stapler, one_fridge_table_pick_stapler, two_fridge_in_stapler, one_fridge_table_in_stapler,
       two_fridge_in_real, one_fridge_table_in_real]
planners: [baseline, pigi, pigi_all, oracle]
problems: 20
