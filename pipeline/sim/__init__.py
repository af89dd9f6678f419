"""The simulation: run specifications, engines, stepping loops and the outcome rules."""

from pipeline.sim import libraries

libraries.install()  # engines import their libraries as installed, whatever folders sit in the working directory
