# One model of the ablation (experiments/ablation_a.yaml):
# AeHRL4 with the paper's network exactly (paper: true: no attention fix, plan-state, time-aware loads or time
# order), on the default trainer (its warm start and entropy schedule): every network ingredient out at once.
name: AeHRL4-papernet
scenario: surveillance
paper: true
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}
  - name: nav
    fields: [nav]
    encoder: {type: hca, heads: 2}
    predecessors: [robot]
  - name: capture
    fields: [capture]
    encoder: {type: hca, heads: 2}
    predecessors: [nav]
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [capture]
trainer:
  type: ppo
  # 20 iterations learn local search's plans (the imitation warm start, 20 gradient steps each),
  # then 20 of PPO (docs/training.md); `imitation: {iterations: 0}` trains with PPO alone, as the
  # paper does
  iterations: 40
  imitation: {iterations: 20, budget: 200, steps: 20}
