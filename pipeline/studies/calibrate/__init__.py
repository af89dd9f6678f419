"""The paper's unknowns calibrated: the setting whose sweep comes closest to Table 2 (Optuna TPE)."""
