"""Seeded, disjoint context streams: one ``SeedSequence`` per (split, seed, index).

Context ``n`` of split ``s`` under seed ``S`` comes from
``SeedSequence(S, spawn_key=(SPLITS[s], n))`` -- the same numbers on every machine, and no
two splits (or indices) ever share a sequence.
"""

from __future__ import annotations

import difflib
from typing import Literal

import numpy as np

from aehrl_core.errors import ArgumentError

Split = Literal["train", "validation", "evaluation"]
SPLITS: dict[str, int] = {"train": 0, "validation": 1, "evaluation": 2}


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
