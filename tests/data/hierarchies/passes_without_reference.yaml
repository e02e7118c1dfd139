# Broken on purpose: passes without a reference plan to decode against.
name: AtRL-broken
passes: 4
options:
  - name: all
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention}
