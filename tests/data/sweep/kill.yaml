# For the kill-and-rerun test: one short cell that finishes early, one long enough to be interrupted
# after its first checkpoints.
name: kill
grid:
  hierarchies:
    - {hierarchy: hrl2, iterations: 2}
    - {hierarchy: atrl, iterations: 30}
  scenarios: [setting_a]
  seeds: [0]
trainer: {batch_contexts: 4, samples_per_context: 2, minibatch: 8, epochs: 1, validation_contexts: 4,
          validate_every: 2}
evaluation: {episodes: 3}
retries: 1
