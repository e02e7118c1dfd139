# A sweep with one broken model beside a good one: the broken cell is reported, the good one finishes.
name: broken
grid:
  hierarchies: [broken.yaml, hrl2]
  scenarios: [setting_a]
  seeds: [0]
iterations: 2
trainer: {batch_contexts: 4, samples_per_context: 2, minibatch: 8, epochs: 1, validation_contexts: 4,
          validate_every: 2, imitation: {iterations: 0}}
evaluation: {episodes: 3, pictures: false}  # pictures: tests/evaluate/test_mlflow_server.py
retries: 1
