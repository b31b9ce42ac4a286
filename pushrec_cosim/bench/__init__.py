"""Benchmarks behind ``pushrec bench``: one module per target, each with ``run(repeats)``."""
