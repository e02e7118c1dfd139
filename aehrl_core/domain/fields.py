"""Decision fields: what a plan decides per task, and among which candidates.

A scenario declares its fields; hierarchies group them into options. Candidates are the
entities of one kind (``robots`` or ``humans``) plus, optionally, one reserved token
(``auto`` / ``onboard``) that every team has -- so one network serves any team size.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class DecisionField:
    name: str
    candidates: Literal["robots", "humans"]
    token: str | None = None  #: reserved choice besides the entities (e.g. "auto"), index 0 when present

    def choices(self, ids: list[str]) -> list[str]:
        """Every value this field may take for a team whose entities of this kind are ``ids``."""
        return ([self.token] if self.token else []) + list(ids)

    @property
    def offset(self) -> int:
        """Index of entity 0 in this field's index arrays: 1 when the token takes index 0, else 0."""
        return 1 if self.token else 0
