"""One grid in several engines and timesteps, and which conclusions survive a change of engine."""
