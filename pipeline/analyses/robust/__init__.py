"""Robust designs: each design's probability of success under workshop tolerances and the numerics."""
