# yaml-language-server: $schema=../../../docs/hierarchy.schema.json
# Two options for the inspection mission (the aehrl-inspection plugin, docs/plugins.md): first which drone
# films each pylon, then who reviews its footage, seeing the drones chosen above through A_pre.
name: Inspect2
description: drone per pylon, then its reviewer (onboard or an inspector), HCA over the drones chosen
scenario: inspection
embedding: {type: recurrent, d: 16}
options:
  - name: fly
    fields: [robot]
    encoder: {type: cross_attention, heads: 2}   # the first option has nothing above it
  - name: review
    fields: [detect]
    encoder: {type: hca, heads: 2}
    predecessors: [fly]
trainer:
  type: ppo
  iterations: 30
  batch_contexts: 32
  validate_every: 5
