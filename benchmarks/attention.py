"""How selective a trained model's attention is, where it goes, and what it is worth to the plans.

On the greedy decode of ``--episodes`` evaluation contexts ``("evaluation", --seed, 0..N-1)`` of the model's
own setting, in one batch, per option:

- the mean entropy of every attention row (every head, entity and option) as a fraction of ``log F`` (1:
  uniform over the F tokens, 0: all weight on one token), the measure the trainer logs at every validation
  (``val/attention_entropy/<option>``), and the mean largest weight as a multiple of ``1/F``;
- where a task's attention goes: the weight (heads averaged) on the entity each decision field of the plan
  names for that task (its robot, its nav human, ...), as a multiple of ``1/F``, and each attribute's share of
  the weight (humans, robots, tasks) beside the share uniform attention gives it;
- with ``--uniform``: the mean expected score of the greedy plans as decoded, then with one option's attention
  made uniform at inference (its query projections zeroed: every logit 0), then with all of them uniform.

    .venv/bin/python benchmarks/attention.py RUN [RUN ...] [--episodes 100] [--seed 0] [--uniform]
"""

from __future__ import annotations

import argparse
import contextlib
import copy

import numpy as np
import torch

import aehrl_core as ae
from aehrl_core.models.batch import ATTRIBUTES
from aehrl_core.models.encoders.hca import AttributeAttention
from aehrl_core.train.trainer import attention_entropy


def _where(maps: dict[str, torch.Tensor], actions: dict[str, np.ndarray], scenario, sizes: dict[str, int]) -> str:
    """One option's attention: on the entities the plan names per task, and per attribute (see the module)."""
    tokens = sum(sizes.values())
    start = dict(zip(ATTRIBUTES, np.cumsum([0] + [sizes[a] for a in ATTRIBUTES])))
    tasks = maps["tasks"].mean(1).numpy()  # (B, j, F), heads averaged
    rows, cols = np.indices(tasks.shape[:2])
    named = []
    for field in scenario.decision_fields:
        values = actions[field.name] - field.offset  # below 0: a token such as auto or onboard, no entity
        known = values >= 0
        if known.any():
            weight = tasks[rows, cols, start[field.candidates] + np.maximum(values, 0)][known].mean() * tokens
            named.append(f"its {field.name} {weight:.1f}x")
    shares = [f"{a} {tasks[..., start[a]:start[a] + sizes[a]].sum(-1).mean():.2f} ({sizes[a] / tokens:.2f})"
              for a in ATTRIBUTES]
    return f"    a task's weight on {', '.join(named)} of 1/F; shares {', '.join(shares)}"


@contextlib.contextmanager
def _uniform(policy: torch.nn.Module, options: set[str]):
    """``policy`` with the options named in ``options`` attending uniformly, its weights restored after."""
    saved = copy.deepcopy(policy.state_dict())
    for o in policy.options:
        if o.name in options:
            for block in o.encoder.modules():
                if isinstance(block, AttributeAttention):
                    torch.nn.init.zeros_(block.w_q.weight)
    try:
        yield policy
    finally:
        policy.load_state_dict(saved)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="trained model folders (or runs:/ URIs)")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--uniform", action="store_true", help="score the plans with each option's attention uniform")
    args = parser.parse_args(argv)
    for run in args.runs:
        trained = ae.load_policy(run)
        scenario = trained.scenario
        contexts = list(scenario.contexts("evaluation", args.seed, args.episodes))
        batch = trained.policy.batch(contexts)  # with its reference plans, where the model has a reference
        with torch.no_grad():
            out = trained.policy(batch, greedy=True, return_attention=True)
        actions = {f: a.numpy() for f, a in out.actions.items()}
        sizes = dict(zip(ATTRIBUTES, contexts[0].sizes()))
        print(f"{run} ({trained.meta['model']}, {scenario.name}, {args.episodes} evaluation contexts)")
        for option, maps in (out.attention or {}).items():
            tokens = next(iter(maps.values())).shape[-1]
            peak = torch.cat([w.reshape(-1, tokens) for w in maps.values()]).max(-1).values.mean() * tokens
            print(f"  {option:<10} entropy {attention_entropy(maps):.3f} of log F   largest weight {peak:.2f} x 1/F"
                  f"   (F = {tokens})")
            print(_where(maps, actions, scenario, sizes))
        if not out.attention:
            print("  no attention (an encoder without it)")
        elif args.uniform:
            compiled = [scenario.compile(c) for c in contexts]
            cases = {"as trained": set(), **{f"{o} uniform": {o} for o in out.attention},
                     "every option uniform": set(out.attention)}
            for what, options in cases.items():
                with _uniform(trained.policy, options) as policy, torch.no_grad():
                    choices = policy.choices(policy(batch, greedy=True).actions)
                score = np.mean([scenario.expected(c, ch).score for c, ch in zip(compiled, choices)])
                print(f"  greedy plans, {what:<22} {score:8.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
