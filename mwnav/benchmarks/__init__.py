"""Benchmarks behind ``mwnav bench NAME``: each prints a table of medians measured in one run."""
