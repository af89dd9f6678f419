# @package _global_
# Calibrated setting: trial 4 of study 'calibrate', objective 2.815116
# on grid step 5.0 mm, engine mujoco. Written by python -m pipeline.calibrate.
# For python -m pipeline: the frame is folded into the grid box.
outcome:
  contact_distance: 0.6558719473682894
robot:
  stop_lower_deg:
  - 8.362871681672644
  - -100.0
  - 0.0
sim:
  friction: 0.8935471974998055
  mujoco:
    solref_timeconst: 0.006146859347535924
  dt: 0.0005213143476797424
tendon:
  model: wire
grid:
  x_h:
  - -9.624203991
  - 20.375796009
  y_h:
  - -112.262642045
  - -82.262642045
  x_k:
  - -24.624203991
  - 5.375796009
  y_k:
  - -226.012642045
  - -196.012642045
