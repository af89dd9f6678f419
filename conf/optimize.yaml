# The search for a robot that lands (docs/optimize.md): python -m pipeline.optimize [overrides].
# The study searches `search` from the configured robot and design and scores each trial by the Wilson
# lower bound of its ensemble under the robust group's factors: a builder's tolerances, judged in every
# engine of the study (the worst engine's bound) for the trials that reach the last rung. It starts at
# conf/optimized/best.yaml, the winner of the MuJoCo-only study at the robust group's own ranges, which came
# from Table 1's robot and the paper grid's most reliable design:
#   python -m pipeline.optimize robust=default optimize.engines=[] optimize.paired=false \
#       optimize.study_name=optimize optimize.trials=1500 '~optimized'
defaults:
  - optimize_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: mujoco            # the fast engine for the search; the winner is checked in optimize.verify
  - outcome: paper
  - design: best_robust    # the paper grid's most reliable design in MuJoCo (docs/robust.md)
  - executor: local
  - robust: builder        # a laser cutter's, a kitchen scale's and a protractor's tolerances
  - search: default
  - _self_
  - optimized: best        # the start: the winner at the robust group's own ranges (robust=default)

optimize:                  # OUR CHOICE: a search in one engine finds that engine's robot (docs/optimize.md)
  trials: 700              # OUR CHOICE: what fits within an hour on two cores (docs/optimize.md, "Cost")
  engines: [pybullet, ode] # every trial that survives MuJoCo's rungs is judged in these too
  paired: true             # a new incumbent must beat the old one on the same members in every engine
  study_name: builder      # its winners are named <start robot>-builder-seed<seed>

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
