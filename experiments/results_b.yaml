# The budgets behind docs/results.md, setting (b): AeHRL4, its ablations AtHRL4 and HRL4 and the
# flat AtRL, one seed, 40 PPO iterations each (the hierarchies' trainer settings otherwise),
# on the 500 evaluation contexts of seed 0.
# Sized for one 2-core machine (see docs/results.md for the times); the paper's full grid with
# three seeds and full budgets is experiments/paper.yaml, for a cluster (docs/scaling.md).
#   aehrl sweep experiments/results_b.yaml --max-concurrent 2
name: results_b
description: docs/results.md, setting (b)
grid:
  hierarchies: [aehrl4, athrl4, hrl4, atrl]
  scenarios: [setting_b]
  seeds: [0]
iterations: 40
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@2000]
retries: 1
