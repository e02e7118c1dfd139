# The budgets behind docs/results.md, setting (a): the four models `make demo` trains, on the same
# budgets (AeHRL4 280 PPO iterations, AtHRL4, HRL4 and AtRL 140), one seed, evaluated on the 500
# evaluation contexts of seed 0 beside random, greedy and local_search@8000.
# docs/results.md's table for (a) evaluates the demo's own checkpoints on those 500 contexts
# (the command is there); this file trains them again as sweep cells (threads 1, no process pool).
#   aehrl sweep experiments/results_a.yaml --max-concurrent 2
name: results_a
description: docs/results.md, setting (a)
grid:
  hierarchies:
    - {hierarchy: aehrl4, iterations: 280}
    - {hierarchy: athrl4, iterations: 140}
    - {hierarchy: hrl4, iterations: 140}
    - {hierarchy: atrl, iterations: 140}
  scenarios: [setting_a]
  seeds: [0]
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@8000]
retries: 1
