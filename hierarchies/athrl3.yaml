# AtHRL3 (ablation): the AeHRL3 hierarchy with cross-attribute attention and no A_pre.
# SPEC section 6; trainer settings documented in docs/training.md.
name: AtHRL3
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}
  - name: navcap
    fields: [nav, capture]
    encoder: {type: cross_attention, heads: 2}
  - name: detect
    fields: [detect]
    encoder: {type: cross_attention, heads: 2}
trainer:
  type: ppo
