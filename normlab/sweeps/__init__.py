"""Sweeps of experiments on a cluster or locally: configs, task files, the store and results."""
