# Broken on purpose: a reference with an encoder that takes no A_pre, so the option could not see it.
name: WP1-broken
reference: greedy
options:
  - name: plan
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention}
    policy: {type: nar}
