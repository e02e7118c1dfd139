# Broken on purpose: the shared baseline is the mean over a context's samples, so it needs two.
name: AtRL-broken
options:
  - name: assign
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention}
trainer:
  type: ppo
  baseline: shared
  samples_per_context: 1
