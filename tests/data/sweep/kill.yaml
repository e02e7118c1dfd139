# For the kill-and-rerun test: one short cell that finishes early, one that stops at a gate after
# its second checkpoint (iteration 4) until the test opens it (tests/data/plugins/gate).
name: kill
grid:
  hierarchies:
    - {hierarchy: gated/hrl2.yaml, iterations: 2}
    - {hierarchy: gated/atrl.yaml, iterations: 6}
  scenarios: [setting_a]
  seeds: [0]
trainer: {type: gated, gate_at: 4, batch_contexts: 4, samples_per_context: 2, minibatch: 8, epochs: 1,
          validation_contexts: 4, validate_every: 2}
evaluation: {episodes: 3, pictures: false}  # pictures: tests/evaluate/test_mlflow_server.py
retries: 1
