"""aehrl-inspection: an example scenario plugin, a second mission beside surveillance (docs/plugins.md)."""

__version__ = "0.1.0"
