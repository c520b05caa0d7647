"""nace: the Non-Axiomatic Causal Explorer learning ASCII grid worlds from scratch."""

__version__ = "0.1.0"
