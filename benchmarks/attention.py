"""How selective a trained model's attention is: each option's mean attention entropy on evaluation contexts.

The entropy of every attention row (every head, entity and option), as a fraction of ``log F`` (1: uniform
over the F tokens, 0: all weight on one token), averaged per option over the greedy decode of
``--episodes`` evaluation contexts ``("evaluation", --seed, 0..N-1)`` of the model's own setting, in one
batch. The same measure the trainer logs at every validation (``val/attention_entropy/<option>``); this
measures it on unseen contexts. Also the mean largest weight as a multiple of ``1/F``.

    .venv/bin/python benchmarks/attention.py RUN [RUN ...] [--episodes 100] [--seed 0]
"""

from __future__ import annotations

import argparse

import torch

import aehrl_core as ae
from aehrl_core.models.batch import ContextBatch
from aehrl_core.train.trainer import attention_entropy


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="trained model folders (or runs:/ URIs)")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for run in args.runs:
        trained = ae.load_policy(run)
        scenario = trained.scenario
        batch = ContextBatch.from_contexts(scenario, list(scenario.contexts("evaluation", args.seed, args.episodes)))
        with torch.no_grad():
            out = trained.policy(batch, greedy=True, return_attention=True)
        print(f"{run} ({trained.meta['model']}, {scenario.name}, {args.episodes} evaluation contexts)")
        for option, maps in (out.attention or {}).items():
            tokens = next(iter(maps.values())).shape[-1]
            peak = torch.cat([w.reshape(-1, tokens) for w in maps.values()]).max(-1).values.mean() * tokens
            print(f"  {option:<10} entropy {attention_entropy(maps):.3f} of log F   largest weight {peak:.2f} x 1/F"
                  f"   (F = {tokens})")
        if not out.attention:
            print("  no attention (an encoder without it)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
