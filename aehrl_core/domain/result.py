"""What a simulation returns: scores, makespan, per-task records and per-human busy intervals."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass(frozen=True)
class TaskRecord:
    robot: str
    nav: str
    capture: str
    detect: str
    arrive: float  #: at the POI
    capture_end: float
    start: float  #: of the classification (= capture_end when onboard)
    end: float
    quality: str
    p: float  #: success probability of the classification
    points: float
    scored: bool = True  #: False when the classification ends after the deadline


@dataclass(frozen=True)
class BusyInterval:
    start: float
    end: float
    activity: str  #: nav | capture | classify
    task: str
    robot: str


@dataclass(frozen=True)
class SimulationResult:
    expected: float  #: sum of points (2P - 1), exact
    normalised: float  #: expected / sum of points
    makespan: float
    total_points: float
    fidelity: str
    sampled: float | None = None  #: with a sampling seed
    sample_seed: int | None = None
    tasks: dict[str, TaskRecord] = field(default_factory=dict)  #: in context order
    humans: dict[str, list[BusyInterval]] = field(default_factory=dict)
    robots: dict[str, float] = field(default_factory=dict)  #: time back at base

    def to_data(self) -> dict:
        """Plain JSON-ready data."""
        return asdict(self)
