# The reproduction of the paper's claims, setting (c): the training seed is the unit.
# AeHRL4, AeHRL3, AeHRL2, the ablations AtHRL4 and HRL4, and the flat AtRL, seeds [0, 1, 2], each on
# the same budget: 20 PPO iterations x 32 contexts x 8 sampled plans = 5120 simulated plans per
# model (no imitation warm start for any), the trainer's defaults otherwise. 18 training cells,
# then random (the paper's RA), greedy and local_search@1000, all on the same 500 evaluation
# contexts of seed 0. `aehrl compare` on its reports gives the seed-level tests (docs/results.md).
# Every model starts from scratch, every model alike: (a) and then (c) would need about 8 h of this
# project's 2-core machine, so (c) is sized to run alone in under two hours. Two cells run
# side by side, one torch thread each, simulating in their own process: the two cores, not four
# threads on them. Local search runs at 1,000 simulations: at 2,000 a 200-POI plan takes about 9 s
# beside a training cell, 76 min for 500 contexts on one core.
#   aehrl sweep experiments/reproduce_c.yaml --max-concurrent 2
name: reproduce_c
description: setting (c), equal budgets, seeds as the unit
grid:
  hierarchies: [aehrl4, aehrl3, aehrl2, athrl4, hrl4, atrl]
  scenarios: [setting_c]
  seeds: [0, 1, 2]
iterations: 20
trainer: {batch_contexts: 32, samples_per_context: 8, threads: 1, workers: 0, imitation: {iterations: 0}}
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@1000]
retries: 1
