# AeHRL4 (the paper's model): HCA encoders, each option sees the option above through A_pre.
# docs/model.md §6 (the decision hierarchy); trainer settings documented in docs/training.md.
name: AeHRL4
scenario: surveillance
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
