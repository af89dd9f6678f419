# `robust=quick`: the robust stage at a size for trying things out (`make smoke` in seconds): fewer runs per
# design, fewer refined designs, shorter tolerance curves. Its intervals are wide: not for answers.
defaults:
  - default
  - _self_
max_runs: 16
refine: 2
refine_runs: 32
refine_rounds: 1
tolerance_runs: 8
recordings: 4
