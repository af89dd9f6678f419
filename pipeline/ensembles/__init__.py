"""Ensembles of one design under workshop tolerances and the numerics: the factors, p_success with its
interval, the ranking of designs and recordings of members side by side; several studies share them."""
