# AtRL (baseline, the prior work as a single option): cross-attribute attention, no hierarchy.
# docs/model.md §6 (the decision hierarchy); trainer settings documented in docs/training.md.
name: AtRL
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: assign
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention, heads: 2}
trainer:
  type: ppo
  # 20 iterations learn local search's plans (the imitation warm start, 20 gradient steps each),
  # then 20 of PPO (docs/training.md); `imitation: {iterations: 0}` trains with PPO alone, as the
  # paper does
  iterations: 40
  imitation: {iterations: 20, budget: 200, steps: 20}
