# AeHRL3 (the paper's model): HCA encoders, each option sees the option above through A_pre.
# SPEC section 6; trainer settings documented in docs/training.md.
name: AeHRL3
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}
  - name: navcap
    fields: [nav, capture]
    encoder: {type: hca, heads: 2}
    predecessors: [robot]
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [navcap]
trainer:
  type: ppo
