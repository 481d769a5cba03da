"""Benchmarks: `python -m bench` (see bench/__main__.py). Not tests: nothing here asserts a time.

Machines here are shared and noisy, so every figure that compares renderers is a ratio of
times measured in the same run.
"""
