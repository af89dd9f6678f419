"""Section 4 run forwards: designs with a vertical toe force at each crouch, simulated, beside the grid's best."""
