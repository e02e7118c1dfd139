"""aehrl-quadruped: an example plugin adding a legged robot type. Copy it to start your own."""

__version__ = "0.2.0"
