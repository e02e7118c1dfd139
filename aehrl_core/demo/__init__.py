"""``make demo`` (``python -m aehrl_core.demo``): the paper's experiment, trained, evaluated, compared and drawn.

``command.py`` is the command and its steps, ``jobs.py`` which trainings and evaluations it runs (and which it
skips as done), ``pool.py`` the worker processes that run them, two at a time, and Ctrl-C, ``worker.py`` what one
worker runs. docs/demo.md has the budgets and the times.
"""
