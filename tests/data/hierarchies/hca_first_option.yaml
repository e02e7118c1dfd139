# Broken on purpose: HCA on the first option, which has no predecessors to embed.
name: AeHRL2-broken
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder:
      type: hca
      heads: 2
  - name: detect
    fields: [detect]
    encoder: {type: hca}
    predecessors: [allocate]
