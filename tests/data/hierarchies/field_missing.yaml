# Broken on purpose: no option fills 'capture'.
name: AeHRL3-broken
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention}
  - name: nav
    fields: [nav]
    encoder: {type: hca}
    predecessors: [robot]
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecessors: [nav]
