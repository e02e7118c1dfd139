"""Evaluation: runs over the evaluation stream, t-tests, comparison tables and pictures."""
