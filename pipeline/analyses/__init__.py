"""Analyses beyond the nominal study: robust designs, the paper's unknowns, engines compared."""
