# AtHRL4 (ablation): the AeHRL4 hierarchy with cross-attribute attention and no A_pre.
# docs/model.md §6 (the decision hierarchy); trainer settings documented in docs/training.md.
name: AtHRL4
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}
  - name: nav
    fields: [nav]
    encoder: {type: cross_attention, heads: 2}
  - name: capture
    fields: [capture]
    encoder: {type: cross_attention, heads: 2}
  - name: detect
    fields: [detect]
    encoder: {type: cross_attention, heads: 2}
trainer:
  type: ppo
  # 20 iterations learn local search's plans (the imitation warm start, 20 gradient steps each),
  # then 20 of PPO (docs/training.md); `imitation: {iterations: 0}` trains with PPO alone, as the
  # paper does
  iterations: 40
  imitation: {iterations: 20, budget: 200, steps: 20}
