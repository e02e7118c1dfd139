# Broken on purpose: cross-attribute attention ignores predecessors (AtHRL has no A_pre).
name: AtHRL2-broken
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: cross_attention}
  - name: detect
    fields: [detect]
    encoder: {type: cross_attention}
    predecessors: [allocate]
