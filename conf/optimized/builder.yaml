# @package _global_
# A robot a builder can make (docs/optimize.md, "The builder's study"): the winner of the default study
# (python -m pipeline.optimize --default-study, seed 0, trial 804), searched under robust=builder across
# MuJoCo, pybullet and ODE from conf/optimized/best.yaml. Under robust=builder, 512 fresh runs each: 489 in
# MuJoCo (0.955 [0.933, 0.970]), 479 in pybullet (0.936 [0.911, 0.954]), 500 in ODE (0.977 [0.959, 0.987]);
# in Drake, held out from the search, 440 (0.859 [0.827, 0.887]). Its wire travels 47.3 mm to lift-off, beyond
# the CDUJ6-30's 30 mm stroke: build it with a longer stroke (docs/optimize.md).
# Use: python -m pipeline.jump +optimized=builder (any engine), python -m pipeline.margin optimized=builder.
robot:
  name: builder-seed0
  foot:
    width: 87.22347207268437
    mass: 24.713317087260574
  actuator_center:
  - -13.802092099540609
  - -44.52186165251793
  p0a:
  - -13.802092099540609
  - -68.52186165251791
  p3a:
  - -13.596666652617555
  - 2.47345014051799
  foot_behind_ankle: 3.0874385974241334
  crouch_deg:
  - 132.31568412053028
  - -108.52351576252784
  - 143.23199714875585
  stop_lower_deg:
  - 0.0
  - -108.52351576252784
  - 0.0
  stop_upper_deg:
  - 132.31568412053028
  - 0.0
  - 143.23199714875585
  kp_flight: 0.0261143323698254
  kd_flight: 0.015121855600183554
actuator:
  tension: 11.795054165599986
design:
  x_h: 42.033419147624656
  y_h: ${jw.hip:29.282087629748503}
  x_k: -8.017171385173928
  y_k: ${jw.knee:26.35016272653553}
