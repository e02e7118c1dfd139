"""Pictures, each returning a :class:`~aehrl_core.pictures.figure.Picture` of exactly the data it drew:
``training.py`` (a run's curve, learning curves across seeds), ``mission.py`` (a plan's timeline and map),
``attention.py`` (the HCA heat map), ``comparison.py`` (the comparison bar chart, the pareto front).
"""
