# Test copy of hierarchies/atrl.yaml trained by the gated trainer (tests/data/plugins/gate).
# AtRL (baseline, the prior work as a single option): cross-attribute attention, no hierarchy.
# docs/model.md §6 (the decision hierarchy); trainer settings documented in docs/training.md.
name: AtRL
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: assign
    fields: [robot, nav, capture, detect]
    encoder: {type: cross_attention, heads: 2}
trainer:
  type: gated
