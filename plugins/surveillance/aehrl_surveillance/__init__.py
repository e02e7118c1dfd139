"""aehrl-surveillance: the environmental-surveillance scenario of the AeHRL paper."""

__version__ = "0.1.0"
