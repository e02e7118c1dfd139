# The budgets behind docs/results.md, setting (a): all ten models, one seed, 100 PPO iterations each
# (the hierarchies' trainer settings otherwise), on the 500 evaluation contexts of seed 0.
# Sized for one 2-core machine (see docs/results.md for the times); the paper's full grid with
# three seeds and full budgets is experiments/paper.yaml, for a cluster (docs/scaling.md).
#   aehrl sweep experiments/results_a.yaml --max-concurrent 2
name: results_a
description: docs/results.md, setting (a)
grid:
  hierarchies: [aehrl4, aehrl3, aehrl2, athrl4, athrl3, athrl2, hrl4, hrl3, hrl2, atrl]
  scenarios: [setting_a]
  seeds: [0]
iterations: 100
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@8000]
retries: 1
