# The ablation, setting (a): the default AeHRL4, the default minus each ingredient of the
# plan-aware options (experiments/ablation/: the attention fix, the plan-state, the time-aware loads,
# the time order, the entropy schedule, the width; and all of the network's at once: the paper's network
# exactly), and AtHRL4 and AtRL with the same decoder, each on
# the default budget (hierarchies' trainer: 20 warm-start iterations of local_search@200, 20 gradient
# steps each, then 20 PPO iterations), 128 validation contexts, seeds 0 and 1. The teacher's plans
# depend on the seed, not the model: one cache (imitation.cache) serves all ten models of a seed.
# Then greedy on the same 500 evaluation contexts of seed 0 (local_search@8000 on them is in
# experiments/reproduce_a.yaml's report). docs/training.md holds the table.
#   aehrl sweep experiments/ablation_a.yaml --max-concurrent 2
name: ablation_a
description: setting (a), the default AeHRL4 minus each ingredient, two seeds
grid:
  hierarchies:
    - aehrl4
    - ablation/aehrl4_no_attention_fix.yaml
    - ablation/aehrl4_no_plan_state.yaml
    - ablation/aehrl4_no_time_loads.yaml
    - ablation/aehrl4_context_order.yaml
    - ablation/aehrl4_constant_entropy.yaml
    - ablation/aehrl4_d10.yaml
    - ablation/aehrl4_paper_network.yaml
    - athrl4
    - atrl
  scenarios: [setting_a]
  seeds: [0, 1]
trainer: {validation_contexts: 128, imitation: {cache: sweeps/ablation_a/teacher}}
evaluation:
  episodes: 500
  seed: 0
  baselines: [greedy]
retries: 1
