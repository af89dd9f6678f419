# @package _global_
# Calibrated setting: trial 4 of study 'calibrate', objective 2.815116
# on grid step 5.0 mm, engine mujoco. Written by python -m pipeline.calibrate.
frame:
  dy_mm: 12.737357954745939
  dx_mm: -9.624203991272896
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
