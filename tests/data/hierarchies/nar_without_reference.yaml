# Broken on purpose: the nar policy without a reference plan to decode against.
name: WP1-broken
embedding: {type: linear, d: 16}
options:
  - name: plan
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention}
    policy:
      type: nar
