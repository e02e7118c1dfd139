# The reproduction of the paper's claims, setting (a): the training seed is the unit.
# AeHRL4, AeHRL3, AeHRL2, the ablations AtHRL4 and HRL4, and the flat AtRL, seeds [0, 1, 2, 3, 4], each on
# the same budget: 100 PPO iterations x 64 contexts x 8 sampled plans = 51200 simulated plans per
# model (no imitation warm start for any), the trainer's defaults otherwise. 30 training cells,
# then random (the paper's RA), greedy and local_search@8000, all on the same 500 evaluation
# contexts of seed 0. `aehrl compare` on its reports gives the seed-level tests (docs/results.md).
# Every model starts from scratch (experiments/reproduce_b.yaml starts each from its run here).
# The grid gives every model the same seeds, so AeHRL3 and AeHRL2 get five here too.
#   aehrl sweep experiments/reproduce_a.yaml --max-concurrent 2
name: reproduce_a
description: setting (a), equal budgets, seeds as the unit
grid:
  hierarchies: [aehrl4, aehrl3, aehrl2, athrl4, hrl4, atrl]
  scenarios: [setting_a]
  seeds: [0, 1, 2, 3, 4]
iterations: 100
trainer: {batch_contexts: 64, samples_per_context: 8, imitation: {iterations: 0}}
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@8000]
retries: 1
