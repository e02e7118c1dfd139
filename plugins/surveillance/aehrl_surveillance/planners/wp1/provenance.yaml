# How this planner was trained and how it scores (aehrl_core.planning.planners.Provenance; docs/training.md).
# scores: per setting, the summaries of `aehrl evaluate PLANNER greedy --scenario SETTING --episodes N --seed S`
# (aps, makespan: its one-pass greedy decoding; greedy_aps, greedy_makespan: the greedy baseline's),
# for example  setting_a: {episodes: 500, seed: 0, aps: 650.1, greedy_aps: 628.9, makespan: 4310.0,
# greedy_makespan: 4260.0}; null until they are measured (aehrl_core.planning.planners.score_from_report reads a report).
format: aehrl-planner/1
command: aehrl train wp1 --scenario setting_a --seed 0
seed: 0
commit: 753739c8fa42e9c16bc558ba65ffd816a2596ef6
trained:
  started: '2026-12-20T14:50:15+00:00'
  seconds: 1023.9
  iterations: 1300
  machine: 2-vCPU AMD EPYC VM, Linux x86_64, torch 2.13.0+cpu, shared with other jobs (52 % of a core on average)
scores:  # aehrl evaluate wp1 greedy --scenario SETTING --episodes N --seed 0 (one pass, raw)
  setting_a: {episodes: 500, seed: 0, aps: 641.6, greedy_aps: 618.7, makespan: 4376, greedy_makespan: 4137}
  setting_b: {episodes: 500, seed: 0, aps: 1405.8, greedy_aps: 1389.5, makespan: 6599, greedy_makespan: 6176}
  setting_c: {episodes: 100, seed: 0, aps: 2727.9, greedy_aps: 2879.4, makespan: 8876, greedy_makespan: 6884}
