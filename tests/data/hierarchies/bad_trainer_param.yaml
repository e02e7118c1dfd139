# Broken on purpose: a negative learning rate.
name: AtRL-broken
options:
  - name: assign
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention}
trainer:
  type: ppo
  lr: -1
