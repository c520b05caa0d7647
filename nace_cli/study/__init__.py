"""The research harness: evaluation, learning curves, and the all-knowing reference."""
