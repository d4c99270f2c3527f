"""Experiments: running many solver runs, storing and comparing their results."""
