"""The model: the robot of Table 1, its wire and the design space, in SI units."""
