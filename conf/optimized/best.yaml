# @package _global_
# The winner of the default study (python -m pipeline.optimize, seed 0; docs/optimize.md): 256 fresh runs each,
# p_success 0.91 [0.86, 0.94] in MuJoCo, 0.91 [0.87, 0.94] in pybullet, 0.93 [0.90, 0.96] in ODE; in Drake, held out
# from the search, 0.33 [0.27, 0.39] in Drake (docs/engines.md). Under robust=builder (a workshop's tolerances, 512
# runs each, docs/robust.md): 0.57 in MuJoCo, 0.52 in pybullet, 0.55 in ODE. Its wire travels 45.6 mm to lift-off,
# beyond the CDUJ6-30's 30 mm stroke (docs/build.md).
# Use: python -m pipeline.jump +optimized=best (any engine), python -m pipeline +optimized=best.
robot:
  name: optimize-seed0
  foot:
    width: 74.55789997308744
    mass: 21.12473832570811
  actuator_center:
  - -12.505671994379394
  - -50.23979032321472
  p0a:
  - -12.505671994379394
  - -74.2397903232147
  p3a:
  - -14.072442758034109
  - -2.263703639114873
  foot_behind_ankle: 0.5341210399201508
  crouch_deg:
  - 129.05996880583464
  - -110.487791800114
  - 140.65963788067188
  stop_lower_deg:
  - 0.0
  - -110.487791800114
  - 0.0
  stop_upper_deg:
  - 129.05996880583464
  - 0.0
  - 140.65963788067188
  kp_flight: 0.0059256142161398006
  kd_flight: 0.004311950677791732
actuator:
  tension: 11.35216210117832
design:
  x_h: 33.57602414865156
  y_h: ${jw.hip:28.51635232431967}
  x_k: -2.28859158540902
  y_k: ${jw.knee:25.722335072432827}

