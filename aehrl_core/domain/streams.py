"""Seeded, disjoint streams: one ``SeedSequence`` per (stream, seed, index).

Context ``n`` of split ``s`` under seed ``S`` comes from
``SeedSequence(S, spawn_key=(SPLITS[s], n))`` -- the same numbers on every machine. An evaluation's
other two draws per context take the next keys: the sampled score's draw (:func:`sample_seed`, key 3)
and a seeded baseline's seed (:func:`plan_seed`, key 4). Every first key is in :data:`STREAMS`, once,
so no two streams (or indices) ever share a sequence.
"""

from __future__ import annotations

import difflib
from typing import Literal

import numpy as np

from aehrl_core.errors import ArgumentError

Split = Literal["train", "validation", "evaluation"]
SPLITS: dict[str, int] = {"train": 0, "validation": 1, "evaluation": 2}
#: the first spawn key of every stream drawn from a seed: the three splits, then the evaluation's draws
STREAMS: dict[str, int] = {**SPLITS, "sample": 3, "plan": 4}


def context_rng(split: str, seed: int, index: int) -> np.random.Generator:
    """The generator that draws context ``index`` of ``split`` under ``seed``."""
    if split not in SPLITS:
        near = difflib.get_close_matches(str(split), list(SPLITS), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ArgumentError(f"unknown split '{split}'{hint} (known: {', '.join(SPLITS)})")
    for name, value in (("seed", seed), ("index", index)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ArgumentError(f"{name} must be a non-negative integer, got {value!r}")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(SPLITS[split], index))))


def _draw(stream: str, seed: int, index: int) -> int:
    return int(np.random.SeedSequence(seed, spawn_key=(STREAMS[stream], index)).generate_state(1)[0])


def sample_seed(seed: int, index: int) -> int:
    """The draw seed of evaluation context ``index``'s sampled score: shared by every contender (paired noise)."""
    return _draw("sample", seed, index)


def plan_seed(seed: int, index: int) -> int:
    """The seed a seeded baseline (RA, local search) gets on evaluation context ``index``: fixed per evaluation."""
    return _draw("plan", seed, index)
