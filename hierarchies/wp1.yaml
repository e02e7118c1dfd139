# WP1: one option over every field that sees a whole plan (docs/model.md §6.7 Reference plan). The greedy heuristic's plan is its
# reference: its decisions and its exact outcome (the simulator's records: waits, success, busy shares) enter the
# HCA's A_pre, and a non-autoregressive policy decides every POI at once, its logits biased toward greedy's
# choice, so the untrained model plans what greedy plans and training learns what to change.
# docs/training.md ("Whole-plan options") has the measurements behind these settings.
name: WP1
scenario: surveillance
reference: greedy
embedding: {type: linear, d: 64}
options:
  - name: plan
    fields: [robot, nav, capture, detect]
    encoder: {type: hca, heads: 4, layers: 2, log_scale: true}
    policy: {type: nar, reference_bias: 1.4, bias_per_candidates: true}  # a bonus of 3.0-3.2 on (a), 4.4-4.5 on (c)
trainer:
  type: ppo
  iterations: 1300  # its time: docs/training.md, "Training WP1"
  batch_contexts: 32
  samples_per_context: 16
  context_pool: 768
  epochs: 1
  minibatch: 512
  lr: 3.0e-4
  lr_schedule: constant
  entropy_coef: 0.005
  entropy_final: null
  validate_every: 100
  threads: 1  # two intra-op threads ran the update 2.6x slower here (the simulator workers use the cores)
