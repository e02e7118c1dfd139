# How this planner was trained and how it scores (aehrl_core.planning.planners.Provenance; docs/training.md).
# scores: per setting, the summaries of `aehrl evaluate PLANNER greedy --scenario SETTING --episodes N --seed S`
# (aps, makespan: its one-pass greedy decoding; greedy_aps, greedy_makespan: the greedy baseline's),
# for example  setting_a: {episodes: 500, seed: 0, aps: 650.1, greedy_aps: 628.9, makespan: 4310.0,
# greedy_makespan: 4260.0}; null until they are measured (aehrl_core.planning.planners.score_from_report reads a report).
format: aehrl-planner/1
command: aehrl train wp1 --scenario setting_a --seed 0 && aehrl train wp1 --scenario setting_mix --init runs/wp1-setting_a-s0
  --seed 0 --iterations 600 --set entropy_coef=0.0 --set validate_every=50
seed: 0
commit: ac075076e8ccdea566300c253847e08fa8f1fc35
trained:
  started: '2026-12-25T16:09:38+00:00'
  seconds: 706.7
  iterations: 1900
  machine: 2-vCPU AMD EPYC VM (EPYC-2), Linux x86_64, torch 2.13.0+cpu; 144 % and 132 % CPU (the two runs); helper jobs beside
    them at nice 19
  cpu: AMD EPYC
  torch: 2.13.0+cpu
  first_iterations:
  - iteration: 0.0
    train/score_mean: 554.7323985575025
    train/reward_mean: 0.44879166637716894
    train/score_best_of_n: 634.1616402729451
    train/makespan_mean: 4597.066164121252
    lr: 0.0003
    entropy_coef: 0.005
    train/reference_score_mean: 733.3027817174298
    train/vs_reference: 0.7564847868956572
    train/changed_vs_reference: 0.198154296875
    options/plan/entropy: 0.8243482112884521
    losses/policy: -7.860362138956134e-09
    losses/value: 0.0
    losses/entropy: 0.8243482112884521
    train/kl: 0.0
    train/clipfrac: 0.0
  - iteration: 1.0
    train/score_mean: 431.9910865488713
    train/reward_mean: 0.34646524001829593
    train/score_best_of_n: 496.2535525134065
    train/makespan_mean: 4473.83454863901
    lr: 0.0003
    entropy_coef: 0.005
    train/reference_score_mean: 566.4625718415218
    train/vs_reference: 0.762611879447754
    train/changed_vs_reference: 0.200322265625
    options/plan/entropy: 0.8311737775802612
    losses/policy: -0.0007487494731321931
    losses/value: 0.0
    losses/entropy: 0.819851815700531
    train/kl: 0.00021003819711040705
    train/clipfrac: 0.0
  - iteration: 2.0
    train/score_mean: 491.27596450014016
    train/reward_mean: 0.39434656079055935
    train/score_best_of_n: 563.8620078841265
    train/makespan_mean: 4533.493795229097
    lr: 0.0003
    entropy_coef: 0.005
    train/reference_score_mean: 632.5731306891565
    train/vs_reference: 0.7766310971269358
    train/changed_vs_reference: 0.19583984375
    options/plan/entropy: 0.8171111345291138
    losses/policy: -0.0007679741829633713
    losses/value: 0.0
    losses/entropy: 0.8060637712478638
    train/kl: 0.00016954167222138494
    train/clipfrac: 0.0
scores:
  setting_a:
    episodes: 500
    seed: 0
    aps: 640.5587878441311
    greedy_aps: 618.6711630827305
    makespan: 4399.884982322971
    greedy_makespan: 4137.251807893501
  setting_b:
    episodes: 500
    seed: 0
    aps: 1420.7606394206555
    greedy_aps: 1389.4857697855416
    makespan: 6296.236878216288
    greedy_makespan: 6175.681173327884
  setting_c:
    episodes: 100
    seed: 0
    aps: 2922.2514928380133
    greedy_aps: 2879.3782439890133
    makespan: 7206.985959855345
    greedy_makespan: 6884.316502484958
