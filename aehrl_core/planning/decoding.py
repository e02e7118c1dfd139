"""How a trained policy turns a context into a plan: one frozen :class:`Decoding`, and a contender's name.

A decoding is greedy by default; its settings ask for more, each printed as one ``+`` setting of a contender's
name (``aehrl evaluate``, ``benchmarks/front.py``) and given to ``TrainedPolicy.assign``:

=================  ====================  ==========================================================================
setting            in a name             what it does
=================  ====================  ==========================================================================
``augment=K``      ``+augK``             decode K copies of the context: the square's 8 symmetries about the base,
                                         then entity-order permutations (``symmetries=False``,
                                         ``+nosymmetries``: permutations only)
``samples=N``      ``+samplesN``         the best of N plans per copy, the greedy one included
``polish=CALLS``   ``+polishCALLS``      then the scenario's local search from the best plan, CALLS simulations
``passes=K``       ``+passesK``          a reference model's decodings, each against the best plan so far
                                         (None: its hierarchy's)
``search=CALLS``   ``+search@CALLS``     instead, CALLS simulations of the search the policy guides; on its own
=================  ====================  ==========================================================================

A reference model always keeps its reference's plan where that scores more than its own (``+best`` was that
setting; a name with it is refused with one line saying so).

:class:`ContenderName` is what ``aehrl evaluate`` reads: ``RUN[+SETTING...]`` for a learned contender,
``NAME[@BUDGET]`` for a baseline. Torch-free: the evaluation's baseline workers and the pictures read names too.
"""

from __future__ import annotations

import dataclasses
import numbers
import re
from dataclasses import dataclass
from typing import Any, NamedTuple

from aehrl_core.errors import ArgumentError

#: one ``+`` setting of a name: a counted one, or a flag
_SETTING = re.compile(r"(aug|samples|polish|passes|search@)(\d+)|(best|nosymmetries)")
#: a name's setting -> the field it sets
_FIELD = {"aug": "augment", "samples": "samples", "polish": "polish", "passes": "passes", "search": "search",
          "nosymmetries": "symmetries"}
_KNOWN = "+augK, +samplesN, +polishCALLS, +passesK with whole numbers, +nosymmetries, and +search@CALLS on its own"
#: what a name with ``+best`` (and ``aehrl assign --best``) is told
ALWAYS_BEST = "is always on now: a model with a reference plan never returns a plan worse than its reference's"


def at_least(name: str, value: Any, least: int) -> int:
    """``value`` as an int; :class:`ArgumentError` where it is no whole number (a bool is none) or below ``least``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        kind = "a non-negative integer" if least == 0 else f"at least {least}"
        raise ArgumentError(f"{name} must be {kind}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Decoding:
    """A decoding recipe (the module's table); greedy where nothing is set. Raises :class:`ArgumentError`
    (a ``ValueError``) for a count below its least, or ``search`` beside another setting."""

    augment: int = 1
    samples: int = 1
    polish: int = 0
    passes: int | None = None
    search: int = 0
    symmetries: bool = True

    def __post_init__(self) -> None:
        for name, least in (("samples", 1), ("augment", 1), ("polish", 0), ("search", 0)):
            object.__setattr__(self, name, at_least(name, getattr(self, name), least))
        if self.passes is not None:
            object.__setattr__(self, "passes", at_least("passes", self.passes, 1))
        if not isinstance(self.symmetries, bool):
            raise ArgumentError(f"symmetries must be True or False, got {self.symmetries!r}")
        if self.search and self.replace(search=0, symmetries=True) != Decoding():
            raise ArgumentError("search@CALLS plans on its own: no samples, augment, polish or passes beside it")

    def replace(self, **changes: Any) -> Decoding:
        """This decoding with ``changes``."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def parse(cls, suffix: str, *, name: str | None = None) -> Decoding:
        """``"+aug8+samples4"`` -> ``Decoding(augment=8, samples=4)``; ``""`` is greedy.

        Settings may come in any order, each at most once. Raises :class:`ArgumentError` with one line
        (naming ``name``, the contender, where given) for anything else."""
        who = f"contender {name!r}" if name is not None else f"settings {suffix!r}"
        if suffix and not suffix.startswith("+"):
            raise ArgumentError(f"{who}: settings begin with '+' ({_KNOWN})")
        seen: dict[str, Any] = {}
        for setting in suffix.split("+")[1:]:
            match = _SETTING.fullmatch(setting)
            if match is None:
                raise ArgumentError(f"{who}: unknown setting '+{setting}' (known: {_KNOWN})")
            key = match.group(1).rstrip("@") if match.group(3) is None else match.group(3)
            if key == "best":
                raise ArgumentError(f"{who}: '+best' {ALWAYS_BEST}; drop it")
            if key in seen:
                raise ArgumentError(f"{who}: '+{key}' given twice")
            if match.group(3) is None:
                value = int(match.group(2))
                if value < (0 if key == "polish" else 1):
                    raise ArgumentError(f"{who}: '+{setting}' must be at least 1")
                seen[key] = value
            else:
                seen[key] = False  # +nosymmetries: permutations only
        if "search" in seen and len(seen) > 1:
            raise ArgumentError(f"{who}: '+search@CALLS' plans on its own, without other settings")
        return cls(**{_FIELD[key]: value for key, value in seen.items()})

    def __str__(self) -> str:
        """The settings as a name's suffix, in a fixed order (``""`` for greedy): the inverse of :meth:`parse`."""
        parts = [f"+aug{self.augment}" if self.augment != 1 else "",
                 f"+samples{self.samples}" if self.samples != 1 else "",
                 f"+polish{self.polish}" if self.polish else "",
                 f"+passes{self.passes}" if self.passes is not None else "",
                 f"+search@{self.search}" if self.search else "",
                 "+nosymmetries" if not self.symmetries else ""]
        return "".join(parts)

    @property
    def key(self) -> str:
        """What tells two decodings apart in a cache (an evaluation's parts files): :meth:`__str__`."""
        return str(self)

    def fields(self) -> dict[str, Any]:
        """The settings by name, as an evaluation report's rows hold them."""
        return dataclasses.asdict(self)

    @classmethod
    def from_fields(cls, row: dict[str, Any]) -> Decoding:
        """The decoding of a report's row (:meth:`fields`; a setting the row lacks has its default)."""
        return cls(**{f.name: row[f.name] for f in dataclasses.fields(cls) if f.name in row})


class ContenderName(NamedTuple):
    """A contender as ``aehrl evaluate`` names it: ``RUN[+SETTING...]`` (a learned contender: ``name`` is the run's
    path, ``decoding`` its settings) or ``NAME[@BUDGET]`` (a baseline and its budget in simulator calls)."""

    name: str
    decoding: Decoding = Decoding()
    budget: int | None = None

    @classmethod
    def parse(cls, given: str) -> ContenderName:
        """``runs/aehrl4+aug8+samples4`` -> ``("runs/aehrl4", Decoding(augment=8, samples=4))``,
        ``local_search@8000`` -> ``("local_search", Decoding(), 8000)``. Settings follow the path's last
        component (:meth:`Decoding.parse`); a budget is a whole number of simulator calls, at least 1. Raises
        :class:`ArgumentError` with one line."""
        given = str(given)
        head, sep, last = given.rpartition("/")
        if "+" in last:
            run, plus, settings = last.partition("+")
            if not run:
                raise ArgumentError(f"contender {given!r}: no run path before the '+' settings")
            return cls(head + sep + run, Decoding.parse(plus + settings, name=given))
        name, at, budget = given.partition("@")
        if at and (not budget.isdigit() or int(budget) < 1):
            raise ArgumentError(f"'{given}': the budget after @ must be a whole number of simulator calls, at least 1")
        return cls(name, Decoding(), int(budget) if at else None)

    def __str__(self) -> str:
        return self.name + str(self.decoding) + (f"@{self.budget}" if self.budget is not None else "")
