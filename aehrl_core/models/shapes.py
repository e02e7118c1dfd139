"""Shape assertions for module borders (values stay (B,), never (B, 1))."""

from __future__ import annotations

import torch


def check(t: torch.Tensor, *shape: int | None, name: str = "tensor") -> torch.Tensor:
    """Assert ``t`` has exactly ``len(shape)`` dims and the given sizes (``None`` = any)."""
    if t.dim() != len(shape) or any(s is not None and s != n for s, n in zip(shape, t.shape)):
        want = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name}: expected shape {want}, got {tuple(t.shape)}")
    return t
