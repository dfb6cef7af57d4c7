# Figure 3 in the paper's setting: plain refinement (no conflict-directed backjumping, no shared
# prefixes, no hand or body checks before IK), where a false positive costs what it cost the paper's
# planner; 20 problems per task.
name: tasks_plain
description: >
  Live planning on the four tasks' test sets with plain refinement: every skeleton refined from scratch
  with chronological backtracking, every sampled grasp, placement and base tried by IK. Baseline, PIGI,
  PIGI-0/1, PIGI-all, Oracle.
mode: live
sets: [two_fridge_pick, one_fridge_table_pick, two_fridge_in, one_fridge_table_in]
planners: [baseline, pigi, pigi01, pigi_all, oracle]
refinement: [plain]
problems: 20
