# The robust study as it was before the timestep became an ensemble factor: every run at sim.dt, and that
# study's sampling and screening settings. Gives byte-identical robust results to it (tests/test_robust.py), so
# the measurements made with it (docs/robust.md, "Fixed dt") stay reproducible: `robust=fixed_dt`.
defaults:
  - default
  - _self_
dt_factors: [1]
first_runs: 4
screen_below: 25.0
screen_above: 100.0
refine_runs: 256
refine_rounds: 1
