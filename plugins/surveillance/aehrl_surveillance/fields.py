"""The surveillance scenario's decision fields (docs/model.md §3): per POI its robot, the human who co-drives the
leg to it and the one who co-captures its image (or ``auto``), and who classifies the image (or ``onboard``)."""

from __future__ import annotations

from aehrl_core.domain.fields import DecisionField

ROBOT = DecisionField("robot", "robots")
NAV = DecisionField("nav", "humans", "auto")
CAPTURE = DecisionField("capture", "humans", "auto")
DETECT = DecisionField("detect", "humans", "onboard")
FIELDS = (ROBOT, NAV, CAPTURE, DETECT)
