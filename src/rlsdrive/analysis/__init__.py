"""Records in, numbers out: metrics of a run, statistics over runs, the comparison summary."""
