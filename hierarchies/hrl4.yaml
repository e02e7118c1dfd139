# HRL4 (ablation): the AeHRL4 hierarchy without attention (recurrent embedding, mean pooled).
# SPEC section 6; trainer settings documented in docs/training.md.
name: HRL4
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: none}
  - name: nav
    fields: [nav]
    encoder: {type: none}
  - name: capture
    fields: [capture]
    encoder: {type: none}
  - name: detect
    fields: [detect]
    encoder: {type: none}
trainer:
  type: ppo
