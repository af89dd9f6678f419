# Every run at sim.dt (the timestep is no factor), with the sampling and screening settings that suit it:
# `robust=fixed_dt` (docs/robust.md, "Fixed dt"; tests/test_robust.py holds its results to stored tables).
defaults:
  - default
  - _self_
dt_factors: [1]
first_runs: 4
screen_below: 25.0
screen_above: 100.0
refine_runs: 256
refine_rounds: 1
