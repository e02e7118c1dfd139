"""Scenario-neutral baselines (the scenario plugins add their own, e.g. greedy and local search)."""
