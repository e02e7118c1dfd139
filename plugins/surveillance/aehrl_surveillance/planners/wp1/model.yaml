format: aehrl-checkpoint/1
model: WP1
setting: setting_a
seed: 0
hierarchy:
  name: WP1
  description: ''
  scenario: surveillance
  embedding:
    type: linear
    d: 64
  options:
  - name: plan
    fields:
    - robot
    - nav
    - capture
    - detect
    encoder:
      type: hca
      heads: 4
      layers: 2
    predecessors: []
    policy:
      type: nar
  trainer:
    type: ppo
    iterations: 1300
    batch_contexts: 32
    samples_per_context: 16
    context_pool: 768
    epochs: 1
    minibatch: 512
    lr: 0.0003
    lr_schedule: constant
    entropy_coef: 0.005
    entropy_final: null
    validate_every: 100
    threads: 1
  paper: false
  reference: greedy
  passes: 1
  plan_state: true
trainer:
  type: ppo
  iterations: 1300
  batch_contexts: 32
  samples_per_context: 16
  context_pool: 768
  baseline: shared
  reward: normalised
  epochs: 1
  minibatch: 512
  lr: 0.0003
  lr_schedule: constant
  lr_final: 0.1
  clip: 0.2
  ratio: decision
  entropy_coef: 0.005
  entropy_final: null
  value_coef: 0.5
  max_grad_norm: 1.0
  normalise_advantages: true
  target_kl: null
  validate_every: 100
  validation_contexts: 64
  workers: 2
  threads: 1
  imitation:
    iterations: 0
    teacher: local_search
    budget: 500
    steps: 2
    minibatch: 128
    cache: null
    prune: false
    polish_from: null
    polish_samples: 8
scenario:
  type: surveillance
  name: setting_a
  description: paper setting (a), 5 humans, 7 robots, 50 POIs
  humans: 5
  robots: 7
  tasks: 50
  area:
  - 2000.0
  - 2000.0
  robot_types:
  - uav
  - ugv
  human_model:
    type: paper
    fatigue_clock: shift
  route_planner: nearest_neighbour
  fidelity: kinematic
  deadline_s: null
  physics:
    dt: 0.05
    arrive_tolerance: 0.5
    hover_altitude: 30.0
    climb_rate: 3.0
    turn_rate: 1.0
versions:
  aehrl: 0.1.0
  torch: 2.13.0+cpu
  numpy: 2.4.6
  python: 3.11.7
tracking:
  uri: sqlite:///mlflow.db
  run_id: 51ffe894c0cf40c1b6edec359952e71a
  experiment_id: '1'
iteration: 800
validation:
  iteration: 800
  val/score_mean: 648.5060145165537
  val/normalised_mean: 0.5234086130943418
  val/makespan_mean: 4360.7397757295785
  val/attention_entropy/plan: 0.8195291757583618
  val/reference_score_mean: 619.9913962184546
  val/vs_reference: 1.0459919580691277
  val/changed_vs_reference: 0.198828125
created: '2026-12-20T14:59:17+00:00'
