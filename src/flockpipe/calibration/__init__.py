"""Calibrators: pure functions from simulation artifacts to small parameter tables."""
