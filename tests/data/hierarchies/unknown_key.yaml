# Broken on purpose: 'predecesors' is a typo of 'predecessors'.
name: AeHRL2-broken
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: cross_attention}
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecesors: [allocate]
