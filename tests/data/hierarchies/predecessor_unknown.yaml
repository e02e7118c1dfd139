# Broken on purpose: 'allocat' is not an option ('allocate' is).
name: AeHRL2-broken
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: cross_attention}
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecessors:
      - allocat
