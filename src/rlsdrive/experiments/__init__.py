"""Experiments: the runner, run records, metrics and the comparison."""
