"""Running one navigation: the methods table, the runner, the record, simulated runs and batches."""
