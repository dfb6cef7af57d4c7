# The paper's Figure 3: the four tasks planned live on their test sets' recorded scenes, the five
# planners interleaved problem by problem, today's refinement (issue 30).
name: tasks
description: >
  Live planning on the four tasks' test sets (training instances, unseen scenes): Baseline, PIGI (task
  models), PIGI-0/1, PIGI-all and the Oracle, with today's refinement; 300 s per problem.
mode: live
sets: [two_fridge_pick, one_fridge_table_pick, two_fridge_in, one_fridge_table_in]
planners: [baseline, pigi, pigi01, pigi_all, oracle]
refinement: [ours]
problems: 50
