"""Rerun recordings (.rrd): one jump, several ensemble members side by side, the design space."""
