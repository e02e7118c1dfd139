# Broken on purpose: an encoder nobody registered (a cell of the sweep fails, the others go on).
name: HRL2-broken
scenario: surveillance
options:
  - name: robot
    fields: [robot]
    encoder: {type: transformer_xl}
  - name: route
    fields: [nav, capture, detect]
    encoder: {type: cross_attention}
trainer:
  type: ppo
