# AeHRL2 (the paper's model): HCA encoders, each option sees the option above through A_pre.
# SPEC section 6; trainer settings documented in docs/training.md.
name: AeHRL2
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: cross_attention, heads: 2}
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [allocate]
trainer:
  type: ppo
