# Every committed test set replayed (issue 30, replay mode): what each ordering of the recorded batch
# would have cost, from the recorded labels and per-skeleton effort. Minutes on a 2-core CPU.
name: replay
description: >
  The 14 committed test sets replayed: Baseline, PIGI and PIGI-0/1 with the task models and with PIGI-all,
  the first-feasible oracle (the paper's Oracle) and the cheapest feasible skeleton (a lower bound).
mode: replay
sets: [all]
planners: [baseline, pigi, pigi01, pigi_all, pigi01_all, oracle, cheapest]
