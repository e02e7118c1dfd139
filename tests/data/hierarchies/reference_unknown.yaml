# Broken on purpose: a reference that names no registered baseline.
name: WP1-broken
reference: greedyy
embedding: {type: linear, d: 16}
options:
  - name: plan
    fields: [robot, nav, capture, detect]
    encoder: {type: hca}
    policy: {type: nar}
