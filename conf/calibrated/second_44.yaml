# @package _global_
# Trial 44 of the second calibration study (12 unknowns), objective 3.056568 on the 5 mm grid
# (grid=calib), MuJoCo; docs/calibration.md section 3.0. Not the best: conf/calibrated/best.yaml (2.815116).
frame:
  dy_mm: 9.885379311648762
  dx_mm: -8.211724758302548
outcome:
  contact_distance: 0.7425014685596133
  fall_links:
  - trunk
  - actuator
  - thigh
  - shank
robot:
  stop_lower_deg:
  - 1.676557873596627
  - -100.0
  - 0.0
  foot_behind_ankle: 2.9001770974132293
  foot_side: -0.9471280810312243
  p3a:  # from the ankle
  - -16.16527319923533
  - 0.6216294459362643
sim:
  friction: 0.8403767852975903
  mujoco:
    solref_timeconst: 0.006972858166448324
  dt: 0.0005340271391855625
