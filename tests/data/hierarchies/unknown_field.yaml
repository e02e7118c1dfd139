# Broken on purpose: decision field 'detetc' is a typo of 'detect'.
name: AeHRL2-broken
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: cross_attention}
  - name: detect
    fields: [detetc]
    encoder: {type: hca}
    predecessors: [allocate]
