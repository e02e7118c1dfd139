"""Scenario-neutral data: contexts, plans, decision fields, robot tables, results, seeds."""
