# The tolerance margin of one robot (docs/robust.md, "Tolerance margin"): python -m pipeline.margin [overrides],
# e.g. `+optimized=best robust=builder`. The robot, design and robust group as for the search (conf/optimize.yaml);
# `margin` (scales, runs, seed, engines) as in MarginConfig.
defaults:
  - optimize
  - _self_

hydra:
  run:
    dir: outputs/margin/${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [executor.address, executor.n_jobs]
