"""The human performance model of the paper (Eqs. 1-5, docs/model.md §4.4).

``P_hc = min(1, 0.5 + sin(h_c) E_f(w/3600) E_w(u) sin(h_s) F_s(t_bar))`` for a classification
that starts at ``s``: ``w`` is the working duration (time on shift ``s`` by default, or the busy
time before ``s`` with ``fatigue_clock: busy``), ``u`` the busy fraction of ``[s-300, s]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Literal

from aehrl_core.domain.base import StrictModel
from aehrl_core.domain.context import Human

WINDOW_S = 300.0  #: the workload window; always divides by 300 s, also in the first 5 minutes
#: the largest E_w reaches: the overload branch peaks at u = 5.31 / 8.16 ~ 0.651 with 1.0037 (> 1)
WORKLOAD_MAX = max(1.0, 5.31 * 5.31 / (4 * 4.08) - 0.724)
#: ``(human index, t_bar) -> P``: the most a human can reach on a job of duration ``t_bar``
CeilingFn = Callable[[int, float], float]


def fatigue(hours: float) -> float:
    """E_f: 1 below one hour of work, then linear down to 0.1 at four hours, 0.1 after."""
    if hours < 1.0:
        return 1.0
    if hours <= 4.0:
        return -0.3 * hours + 1.3
    return 0.1


def workload(u: float) -> float:
    """E_w: rises to 1 on [0.45, 0.65), the ideal band, and falls after it."""
    if u < 0.45:
        return -2.47 * u * u + 2.22 * u + 0.5
    if u < 0.65:
        return 1.0
    return -4.08 * u * u + 5.31 * u - 0.724


def complexity(t_bar: float) -> float:
    """F_s: the task-complexity sigmoid of the classification duration ``t_bar`` (seconds)."""
    return 1.0 / (1.0 + math.exp(0.04 * (t_bar - 180.0)))


def busy_in_window(starts: Sequence[float], ends: Sequence[float], s: float) -> float:
    """Busy seconds inside ``[max(0, s-300), s]`` of intervals in time order, all ending by ``s``."""
    lo = s - WINDOW_S
    total = 0.0
    for n in range(len(ends) - 1, -1, -1):
        e = ends[n]
        if e <= lo:
            break
        b = starts[n]
        total += e - (b if b > lo else lo)
    return total


#: ``(human index, start s, busy starts, busy ends, busy total, t_bar) -> P``
SuccessFn = Callable[[int, float, Sequence[float], Sequence[float], float, float], float]


class PaperHumanModel:
    """The paper's human model, registered as ``paper``."""

    class Config(StrictModel):
        fatigue_clock: Literal["shift", "busy"] = "shift"  #: what "working duration" counts

    def __init__(self, config: Config | None = None) -> None:
        self.config = config or self.Config()

    @classmethod
    def from_config(cls, config: Config) -> PaperHumanModel:
        return cls(config)

    def probability(self, human: Human, *, start: float, utilisation: float, working_s: float, t_bar: float) -> float:
        """P_hc for one classification, the readable form of :meth:`for_humans`."""
        p = 0.5 + (math.sin(human.cognitive) * fatigue(working_s / 3600.0) * workload(utilisation)
                   * math.sin(human.skill) * complexity(t_bar))
        return min(1.0, p)

    def for_humans(self, humans: Sequence[Human]) -> SuccessFn:
        """A fast success function bound to one team (what the simulator calls per job)."""
        sin_c = [math.sin(h.cognitive) for h in humans]
        sin_s = [math.sin(h.skill) for h in humans]
        by_busy = self.config.fatigue_clock == "busy"
        fs_cache: dict[float, float] = {}

        def success(h: int, s: float, starts: Sequence[float], ends: Sequence[float],
                    busy_total: float, t_bar: float) -> float:
            u = busy_in_window(starts, ends, s) / WINDOW_S
            fs = fs_cache.get(t_bar)
            if fs is None:
                fs = fs_cache[t_bar] = complexity(t_bar)
            p = 0.5 + sin_c[h] * fatigue((busy_total if by_busy else s) / 3600.0) * workload(u) * sin_s[h] * fs
            return p if p < 1.0 else 1.0

        return success

    def ceiling(self, humans: Sequence[Human]) -> CeilingFn:
        """The best P_hc each human can reach on a job of ``t_bar`` seconds, whatever the plan.

        ``min(1, 0.5 + sin(h_c) * 1 * WORKLOAD_MAX * sin(h_s) * F_s(t_bar))``: no fatigue (E_f = 1, also
        under ``fatigue_clock: busy``) and the workload factor at its peak (:data:`WORKLOAD_MAX`).
        The scenario's upper bound (``aehrl_surveillance.bound``) is built on it.
        """
        gain = [math.sin(h.cognitive) * WORKLOAD_MAX * math.sin(h.skill) for h in humans]

        def best(h: int, t_bar: float) -> float:
            return min(1.0, 0.5 + gain[h] * complexity(t_bar))

        return best
