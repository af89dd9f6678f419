# One jump: `python -m pipeline.jump [overrides]`. Groups: robot, actuator, tendon, sim, outcome, design.
defaults:
  - jump_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: pybullet
  - outcome: paper
  - design: cluster1
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

hydra:
  output_subdir: null      # a single jump writes nothing; keep Hydra from making run folders
  run:
    dir: .
  job:
    chdir: false
