"""Modules the benchmark scripts share; none is run on its own."""
