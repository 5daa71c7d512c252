"""Benchmark suites (MPC variants on the seat loop)."""
