"""Seeded, disjoint context streams: one ``SeedSequence`` per (split, seed, index).

Context ``n`` of split ``s`` under seed ``S`` comes from
``SeedSequence(S, spawn_key=(SPLITS[s], n))`` -- the same numbers on every machine, and no
two splits (or indices) ever share a sequence.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

Split = Literal["train", "validation", "evaluation"]
SPLITS: dict[str, int] = {"train": 0, "validation": 1, "evaluation": 2}


def context_rng(split: str, seed: int, index: int) -> np.random.Generator:
    """The generator that draws context ``index`` of ``split`` under ``seed``."""
    if split not in SPLITS:
        raise ValueError(f"unknown split '{split}' (known: {', '.join(SPLITS)})")
    if seed < 0 or index < 0:
        raise ValueError("seed and index must be non-negative")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(SPLITS[split], index))))
