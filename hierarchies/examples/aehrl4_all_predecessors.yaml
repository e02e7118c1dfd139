# yaml-language-server: $schema=../../docs/hierarchy.schema.json
# AeHRL4 where the last option sees every option above it, not only the one directly above; it
# differs from hierarchies/aehrl4.yaml in detect's predecessors only (an example of authoring a new
# hierarchy: docs/hierarchies.md). The detect option's A_pre sums, per task, the embeddings of the
# chosen robot, nav and capture candidates; a robot's or human's row is the mean over the tasks
# those decisions give it.
name: AeHRL4-all-predecessors
description: AeHRL4 with detect conditioned on robot, nav and capture
scenario: surveillance
embedding: {type: recurrent, d: 32}
options:
  - name: robot
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}   # the first option has no predecessors
  - name: nav
    fields: [nav]
    encoder: {type: hca, heads: 2}
    predecessors: [robot]
  - name: capture
    fields: [capture]
    encoder: {type: hca, heads: 2}
    predecessors: [nav]
  - name: detect
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [robot, nav, capture]   # aehrl4.yaml: [capture]
trainer:
  type: ppo
  # 20 iterations learn local search's plans (the imitation warm start, 20 gradient steps each),
  # then 20 of PPO (docs/training.md); `imitation: {iterations: 0}` trains with PPO alone, as the
  # paper does
  iterations: 40
  imitation: {iterations: 20, budget: 200, steps: 20}
