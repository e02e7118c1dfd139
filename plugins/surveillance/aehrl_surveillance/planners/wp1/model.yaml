format: aehrl-checkpoint/1
model: WP1
setting: setting_mix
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
      log_scale: true
    predecessors: []
    policy:
      type: nar
      reference_bias: 1.4
      bias_per_candidates: true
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
  iterations: 600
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
  entropy_coef: 0.0
  entropy_final: null
  value_coef: 0.5
  max_grad_norm: 1.0
  normalise_advantages: true
  target_kl: null
  validate_every: 50
  validation_contexts: 64
  lookahead: true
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
  name: setting_mix
  description: team sizes from setting (a) to (c), 5-20 humans, 7-24 robots, 50-200
    POIs, drawn per context
  humans:
    min: 5
    max: 20
  robots:
    min: 7
    max: 24
  tasks:
    min: 50
    max: 200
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
init: /tmp/w/shipa/runs/wp1-setting_a-s0
iteration: 350
validation:
  iteration: 350
  val/score_mean: 1771.3534644280799
  val/normalised_mean: 0.5615875641607683
  val/makespan_mean: 6638.576772795692
  val/attention_entropy/plan: 0.6096051670610905
  val/reference_score_mean: 1740.602447712351
  val/vs_reference: 1.017325972566926
  val/changed_vs_reference: 0.17645393171640938
created: '2026-12-25T16:20:11+00:00'
