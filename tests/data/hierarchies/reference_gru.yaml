# Broken on purpose: a reference with the GRU decoder, which does not mark the reference's choice.
name: WP1-broken
reference: greedy
options:
  - name: plan
    fields: [robot, nav, capture, detect]
    encoder: {type: hca}
    policy:
      type: gru
