# The search for a robot that lands (docs/optimize.md): python -m pipeline.optimize [overrides].
# The study starts at the configured robot and design, searches `search` and scores each trial by the
# Wilson lower bound of its ensemble under the robust group's factors.
defaults:
  - optimize_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: mujoco            # the fast engine for the search; the winner is checked in optimize.verify
  - outcome: paper
  - design: best_robust    # the paper grid's most reliable design in MuJoCo (docs/robust.md)
  - executor: local
  - robust: default
  - search: default
  - _self_

robot:                     # the landing PD starts as the paper's one pair; the search varies it
  kp_flight: ${robot.kp}
  kd_flight: ${robot.kd}

hydra:
  run:
    # no time stamp: the same command finds its study again and resumes it
    dir: outputs/optimize/${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [executor.address, executor.n_jobs, optimize.trials, optimize.batch]
