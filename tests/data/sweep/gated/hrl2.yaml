# Test copy of hierarchies/hrl2.yaml trained by the gated trainer (tests/data/plugins/gate).
# HRL2 (ablation): the AeHRL2 hierarchy without attention (recurrent embedding, mean pooled).
# docs/model.md §6 (the decision hierarchy); trainer settings documented in docs/training.md.
name: HRL2
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: allocate
    fields: [robot, nav, capture]
    encoder: {type: none}
  - name: detect
    fields: [detect]
    encoder: {type: none}
trainer:
  type: gated
