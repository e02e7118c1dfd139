"""Intra-option policies (docs/model.md §6.4): ``gru`` (the paper's pointer decoder) and ``nar`` (whole-plan, one pass)."""
