"""A wall time as a person reads it, for what the commands print: ``45 s``, ``12 min``, ``3.5 h``."""

from __future__ import annotations


def duration(seconds: float) -> str:
    """Seconds below 2 minutes, minutes below 2 hours, hours (one decimal) above."""
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min" if seconds < 7200 \
        else f"{seconds / 3600:.1f} h"
