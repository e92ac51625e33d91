"""Benchmarks: seeded scenario suites, contender planners, runs and reports."""
