# experiments/: library target added with its first sources (see docs/architecture.md).
