# HRL3 (ablation): the AeHRL3 hierarchy without attention (recurrent embedding, mean pooled).
# SPEC section 6; trainer settings documented in docs/training.md.
name: HRL3
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: none}
  - name: navcap
    fields: [nav, capture]
    encoder: {type: none}
  - name: detect
    fields: [detect]
    encoder: {type: none}
trainer:
  type: ppo
