# One option deciding both fields of the minimal test scenario.
name: Minimal
scenario: minimal
embedding: {type: recurrent, d: 8}
options:
  - name: assign
    fields: [robot, detect]
    encoder: {type: cross_attention, heads: 1}
trainer:
  type: ppo
