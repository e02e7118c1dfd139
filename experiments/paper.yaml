# The paper's full grid (docs/model.md §7 Evaluation): ten models x three settings x three seeds, each trained with its
# hierarchy's own trainer settings and evaluated on the same 500 unseen contexts of its setting,
# plus the three baselines once per setting: 90 + 9 cells. Run it on a Ray cluster with a shared
# MLflow server (docs/scaling.md):
#   aehrl sweep experiments/paper.yaml --address HEAD:6379 --tracking-uri http://HEAD:5000
name: paper
description: AeHRL, its AtHRL and HRL ablations with 4/3/2 options, AtRL; settings (a), (b), (c)
grid:
  hierarchies: [aehrl4, aehrl3, aehrl2, athrl4, athrl3, athrl2, hrl4, hrl3, hrl2, atrl]
  scenarios: [setting_a, setting_b, setting_c]
  seeds: [0, 1, 2]
evaluation:
  episodes: 500
  seed: 0
  baselines: [random, greedy, local_search@8000]
retries: 1
