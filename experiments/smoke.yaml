# A tiny sweep that exercises every part of the paper's grid in a couple of minutes on a laptop:
# two models x two seeds on setting (a) with toy budgets, and two baselines (six cells).
#   aehrl sweep experiments/smoke.yaml
name: smoke
description: two models, two seeds, setting (a), toy budgets
grid:
  hierarchies: [hrl2, atrl]
  scenarios: [setting_a]
  seeds: [0, 1]
iterations: 4
# two iterations of the warm start (toy teacher, two steps each), then two of PPO: both phases, in seconds
trainer: {batch_contexts: 4, samples_per_context: 2, minibatch: 8, epochs: 1, validation_contexts: 4,
          validate_every: 2, workers: 0, threads: 1, imitation: {iterations: 2, budget: 20, steps: 2}}
evaluation:
  episodes: 5
  seed: 0
  baselines: [random, greedy]
retries: 1
