"""Writes ``decoder_fixture.json``: the plans a fixed policy decodes for a fixed set of contexts.

The policies are freshly built (``build_policy(..., seed=0)``: the weights depend on the seed only) and
decode on one torch thread; the fixture holds, per case, the greedy plans of one batch, the plans
sampled from it with ``torch.Generator().manual_seed(SAMPLE_SEED)``, and the choices of
``TrainedPolicy._choices`` with augmentation and best-of-N (what ``assign`` keeps). The test
(``tests/models/test_decoder_fixture.py``) decodes the same cases with the current code and compares
the index arrays exactly: a faster decoder must give the same plans.

    .venv/bin/python tests/data/make_decoder_fixture.py     # rewrite the fixture (old decoder only)
"""

from __future__ import annotations

import json
from pathlib import Path

import torch

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "decoder_fixture.json"
ROOT = HERE.parents[1]
SAMPLE_SEED = 7
#: (case, hierarchy, scenario, evaluation contexts); aehrl2's first option decodes three fields per POI
CASES = [("aehrl4_a", "aehrl4", "setting_a", 6), ("aehrl4_c", "aehrl4", "setting_c", 2),
         ("aehrl4_a_30min", "aehrl4", "setting_a_30min", 2), ("aehrl2_a", "aehrl2", "setting_a", 3)]
ASSIGN = {"samples": 3, "seed": 5, "augment": 2}  #: the ``_choices`` case, on the first two contexts


def decode_case(hierarchy: str, scenario_name: str, count: int) -> dict[str, dict[str, list[list[int]]]]:
    """``{"greedy": {field: [[...] per context]}, "sampled": ..., "assign": ...}`` under the current code."""
    import aehrl_core as ae
    from aehrl_core.planning.assign import TrainedPolicy
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.models.batch import ContextBatch
    from aehrl_core.models.hierarchy import build_policy

    scenario = ae.load_scenario(scenario_name)
    config = load_hierarchy(ROOT / "hierarchies" / f"{hierarchy}.yaml", plugins=scenario.plugins)
    policy = build_policy(config, scenario, scenario.plugins, seed=0).eval()
    contexts = [scenario.context("evaluation", 0, n) for n in range(count)]
    batch = ContextBatch.from_contexts(scenario, contexts)
    with torch.no_grad():
        greedy = policy(batch, greedy=True).actions
        sampled = policy(batch, generator=torch.Generator().manual_seed(SAMPLE_SEED)).actions
    trained = TrainedPolicy(policy, scenario, {"model": config.name}, str(ROOT))
    chosen = trained._choices(contexts[:2], ASSIGN["samples"], ASSIGN["seed"], ASSIGN["augment"])
    return {"greedy": {f: a.tolist() for f, a in greedy.items()},
            "sampled": {f: a.tolist() for f, a in sampled.items()},
            "assign": {f: [c[f].tolist() for c in chosen] for f in chosen[0]}}


def main() -> None:
    torch.set_num_threads(1)
    data = {"sample_seed": SAMPLE_SEED, "assign": ASSIGN,
            "cases": {name: {"hierarchy": h, "scenario": s, "contexts": n, "plans": decode_case(h, s, n)}
                      for name, h, s, n in CASES}}
    FIXTURE.write_text(json.dumps(data, separators=(",", ":")) + "\n")
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
