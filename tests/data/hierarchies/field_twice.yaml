# Broken on purpose: 'nav' is filled by two options.
name: AeHRL3-broken
options:
  - name: robot
    fields: [robot, nav]
    encoder: {type: cross_attention}
  - name: navcap
    fields:
      - capture
      - nav
    encoder: {type: hca}
    predecessors: [robot]
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecessors: [navcap]
