"""Benchmarks: `python -m bench` (see bench/__main__.py). Not tests: nothing here asserts a time.

    __main__.py       the command: every part in one run, tables, bench.json and bench.png
    renderers.py      renderers on the same scenes in the same run, as ratios (numba, llvmpipe, softpipe)
    reference_cost.py the reference's cost curve over target size and triangle count
    suite.py          the suite's throughput: judged examples per second of a real `conformance run`
    startup.py        cold and warm start, each a fresh subprocess
    scenes.py         the benchmark scenes and the fragments each covers
    plot.py           bench.png

Machines here are shared and noisy, so every figure that compares renderers is a ratio of
times measured in the same run. The benchmarks may import every layer and nothing imports them
(pyproject.toml's import contracts); what they need of a renderer they read from its answer
(Frame.info), never from its private functions.
"""
