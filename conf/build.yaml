# A robot's build kit: python -m pipeline.build [overrides] (docs/build.md). Groups: robot, actuator,
# tendon, sim (the engine of the sheet's nominal jump), outcome, design, robust (the tolerances drawn).
defaults:
  - build_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: mujoco
  - outcome: paper
  - design: cluster1
  - robust: default
  - _self_

# What the parts need beyond the model's points (OUR CHOICE, none is in the paper).
kit:
  joint_hole: 3.0      # [mm] a 3 mm axle or M3 shoulder bolt at hip, knee and ankle
  pulley_hole: 3.0     # [mm] a pulley's M3 axle; the model's pulley has no radius: keep it small (docs/build.md)
  wire_end_hole: 1.5   # [mm] the wire tied through the foot at P3a, or leaving the actuator's rod at P0a
  edge: 4.0            # [mm] plate kept around a hole that lies beyond its link's box (a lever's tab)

hydra:
  run:
    dir: outputs/build/${now:%Y-%m-%d}/${now:%H-%M-%S}_${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
