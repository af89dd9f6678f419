"""The simulation: run specifications, engines, stepping loops and the outcome rules."""
