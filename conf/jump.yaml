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

jump:
  record: false            # true: write the jump's Rerun recording (jump.rrd) into a run directory

hydra:
  # a plain jump writes nothing (no run folder); jump.record=true a run folder like the sweep's, with its config
  output_subdir: ${jumpwire.if:${jump.record},.hydra,null}
  run:
    dir: ${jumpwire.if:${jump.record},'outputs/jump/${now:%Y-%m-%d}/${now:%H-%M-%S}_${hydra.job.override_dirname}',.}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [jump.record]
