"""``aehrl sweep``: the driver (:mod:`.driver`) schedules the grid's cells (:mod:`.cell`) as Ray tasks; the
process guard (:mod:`aehrl_core.guard`) stops what the driver started when it ends."""

from aehrl_core.sweep.driver import CellOutcome, SweepResult, sweep

__all__ = ["CellOutcome", "SweepResult", "sweep"]
