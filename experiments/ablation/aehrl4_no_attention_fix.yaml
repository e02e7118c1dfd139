# One model of the ablation (experiments/ablation_a.yaml):
# AeHRL4's defaults without the attention fix (no pre-LN tokens, no A_pre in the Keys).
name: AeHRL4-noattn
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2, pre_norm: false}
  - name: nav
    fields: [nav]
    encoder: {type: hca, heads: 2, pre_norm: false, action_keys: false}
    predecessors: [robot]
  - name: capture
    fields: [capture]
    encoder: {type: hca, heads: 2, pre_norm: false, action_keys: false}
    predecessors: [nav]
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2, pre_norm: false, action_keys: false}
    predecessors: [capture]
trainer:
  type: ppo
  # 20 iterations learn local search's plans (the imitation warm start, 20 gradient steps each),
  # then 20 of PPO (docs/training.md); `imitation: {iterations: 0}` trains with PPO alone, as the
  # paper does
  iterations: 40
  imitation: {iterations: 20, budget: 200, steps: 20}
