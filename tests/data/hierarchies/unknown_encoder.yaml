# Broken on purpose: encoder type 'hcaa' is a typo of 'hca'.
name: AeHRL4-broken
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}
  - name: nav
    fields: [nav]
    encoder: {type: hcaa, heads: 2}
    predecessors: [robot]
  - name: capture
    fields: [capture]
    encoder: {type: hca, heads: 2}
    predecessors: [nav]
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [capture]
