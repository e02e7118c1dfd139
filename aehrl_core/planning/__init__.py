"""Planning with a trained policy: ``assign.py`` (``load_policy(path).assign(context)``), ``search.py`` (the search a
whole-plan policy guides) and ``planners.py`` (the trained models a plugin ships, torch-free).

Nothing is imported here: ``planners`` stays torch-free for ``aehrl plugins`` and the evaluation's baseline workers.
"""
