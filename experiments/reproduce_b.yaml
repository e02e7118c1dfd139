# The reproduction of the paper's claims, setting (b): the training seed is the unit.
# AeHRL4, AeHRL3, AeHRL2, the ablations AtHRL4 and HRL4, and the flat AtRL, seeds [0, 1, 2], each on
# the same budget: 40 PPO iterations x 64 contexts x 8 sampled plans = 20480 simulated plans per
# model (no imitation warm start for any), the trainer's defaults otherwise. 18 training cells,
# then random (the paper's RA), greedy and local_search@2000, all on the same 500 evaluation
# contexts of seed 0. `aehrl compare` on its reports gives the seed-level tests (docs/results.md).
# Every model starts from its own setting-(a) run of the same seed (`init`: the networks are
# size-agnostic), so run reproduce_a first, from the same working directory: each model has then
# trained on 51200 plans of (a) and 20480 of (b), every model alike.
#   aehrl sweep experiments/reproduce_b.yaml --max-concurrent 2
name: reproduce_b
description: setting (b), equal budgets, seeds as the unit
grid:
  hierarchies: [aehrl4, aehrl3, aehrl2, athrl4, hrl4, atrl]
  scenarios: [setting_b]
  seeds: [0, 1, 2]
iterations: 40
trainer: {batch_contexts: 64, samples_per_context: 8, imitation: {iterations: 0}}
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@2000]
retries: 1
init: sweeps/reproduce_a/cells/{model}-setting_a-s{seed}/model
