"""The mission's two decision fields: per pylon the drone that films it, and who reviews the footage.

A plan's assignment keys are the engine's (``robot``, ``nav``, ``capture``, ``detect``), so the review is the
``detect`` field, with ``onboard`` (the drone's damage detector) as its token. The mission has no co-piloting
and no co-filming: ``nav`` and ``capture`` are not decided, and a plan writes ``auto`` for both.
"""

from __future__ import annotations

from aehrl_core.domain.fields import DecisionField

ROBOT = DecisionField("robot", "robots")
REVIEW = DecisionField("detect", "humans", "onboard")
FIELDS = (ROBOT, REVIEW)
#: the assignment keys this mission does not decide, written ``auto`` in every plan it makes
UNDECIDED = (DecisionField("nav", "humans", "auto"), DecisionField("capture", "humans", "auto"))
