# Broken on purpose: 'nav' names 'capture', which comes after it.
name: AeHRL4-broken
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention}
  - name: nav
    fields: [nav]
    encoder: {type: hca}
    predecessors: [robot, capture]
  - name: capture
    fields: [capture]
    encoder: {type: hca}
    predecessors: [nav]
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecessors: [capture]
