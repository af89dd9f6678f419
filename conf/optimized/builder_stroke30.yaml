# @package _global_
# A robot a builder can make with the paper's cylinder (docs/optimize.md, "A robot for the paper's cylinder"):
# the winner of the builder's study with the CDUJ6-30's 30 mm stroke enforced (actuator.stroke_limit=true: the
# wire pulls while its shortening is below the stroke, then goes slack), searched in MuJoCo, pybullet and ODE:
#   python -m pipeline.optimize optimized=builder_stroke30 search.tension.low=14 optimize.study_name=stroke30
# (seed 0, trial 211 of 700, from a first stroke-limited search's winner). Its numbers under robust=builder are
# in docs/optimize.md. Use: python -m pipeline.jump +optimized=builder_stroke30 (any engine),
# python -m pipeline.margin optimized=builder_stroke30, python -m pipeline.build +optimized=builder_stroke30.
robot:
  name: builder-stroke30
  foot:
    width: 83.8954339285331
    mass: 23.770372946417712
  actuator_center:
  - -13.126782073768709
  - -43.836207319731656
  p0a:
  - -13.126782073768709
  - -67.83620731973164
  p3a:
  - -7.503551433795597
  - 1.0797431534583601
  foot_behind_ankle: 2.658275991957643
  crouch_deg:
  - 124.65658602874976
  - -113.69902762320848
  - 141.0079438182186
  stop_lower_deg:
  - 0.0
  - -113.69902762320848
  - 0.0
  stop_upper_deg:
  - 124.65658602874976
  - 0.0
  - 141.0079438182186
  kp_flight: 0.08475951776854068
  kd_flight: 0.027394172294710136
actuator:
  tension: 19.694711634906756
  stroke_limit: true
design:
  x_h: 42.64328583363787
  y_h: ${jw.hip:28.69840129360928}
  x_k: -36.61266218202292
  y_k: ${jw.knee:26.417483555309957}
