# The settings the paper does not state, each a config key with a plausible range and one line of reason.
# ALL RANGES ARE OUR CHOICE. The defaults (conf/robot, conf/sim, conf/outcome, ...) are untouched: these
# ranges are only read by `python -m pipeline.sensitivity` and `python -m pipeline.calibrate`.
# `engine:` marks a key that only one engine reads; the studies skip it in the others.
friction:
  key: sim.friction
  low: 0.4
  high: 1.2
  reason: "Coulomb mu of a plastic/aluminium foot on a floor: 0.4 (smooth) to 1.2 (rubber); ours 0.8"
contact_distance:
  key: outcome.contact_distance
  low: 0.1
  high: 1.0
  reason: "lift-off tolerance [mm]: below 0.1 the 1 ms step bounces the foot off numerically; MuJoCo lists contacts only within 1 mm"
stroke_limit:
  key: actuator.stroke_limit
  choices: [false, true]
  reason: "when the wire stops pulling: at lift-off only (paper) or also after the cylinder's 30 mm stroke"
tendon:
  key: tendon.model
  choices: [wire, eq1, eq1_flipped, eq1_per_link]
  reason: "the torque model: the energy-consistent wire, or Eq. (1) as printed and its two readings"
dt:
  key: sim.dt
  low: 0.0005
  high: 0.001
  log: true
  reason: "timestep [s]: the paper gives none; 1 ms is ours, below 0.5 ms heights change < 2 mm"
hardness:
  key: sim.mujoco.solref_timeconst
  low: 0.002
  high: 0.01
  log: true
  engine: mujoco
  reason: "stiffness of ground contact AND joint stops [s]: 2 dt (rigid, ours) to 10 ms (soft pad / rubber stop)"
damping:
  key: sim.mujoco.solref_dampratio
  low: 0.3
  high: 1.0
  engine: mujoco
  reason: "inelastic (1, ours) to bouncy (0.3) impacts on ground and stops: MuJoCo's stand-in for restitution"
restitution:
  key: sim.restitution
  low: 0.0
  high: 0.5
  engine: pybullet
  reason: "ground and link bounce (pybullet, ODE): a hard floor 0 to 0.5"
ode_erp:
  key: sim.ode.erp
  low: 0.1
  high: 0.8
  engine: ode
  reason: "ODE (the paper's engine) error reduction for hinges: 0.2 is ODE's default, 0.8 its suggested maximum"
ode_cfm:
  key: sim.ode.contact_cfm
  low: 1.0e-9
  high: 1.0e-4
  log: true
  engine: ode
  reason: "ODE contact softness: 1e-9 rigid (ours) to ODE's single-precision default 1e-5 and above"
hip_stop:
  key: robot.stop_lower_deg.0
  low: -10.0
  high: 20.0
  reason: "hip extension stop [deg]: ours at the straight leg (0); a frame may stop it early or let it pass"
knee_stop:
  key: robot.stop_upper_deg.1
  low: -20.0
  high: 10.0
  reason: "knee extension stop [deg]: ours at 0 (no hyperextension); a real knee stops short of straight"
ankle_stop:
  key: robot.stop_lower_deg.2
  low: -10.0
  high: 30.0
  reason: "ankle extension stop [deg]: ours at 0; the paper's figures show no stop at all"
frame_dx:
  key: frame.dx_mm
  low: -10.0
  high: 10.0
  reason: "Sigma0's origin across the trunk [mm]: its axis (ours) or a face of the 10 mm trunk / 13 mm actuator"
frame_dy:
  key: frame.dy_mm
  low: -10.0
  high: 30.0
  reason: "Sigma0's origin along the trunk [mm]: its tip (ours) or a few mm into a 125 mm link, or our box cut"
frame_flip:
  key: frame.flip_x
  choices: [false, true]
  reason: "which way x points: forward (ours) or backward (P0a behind the trunk either way)"
foot_behind:
  key: robot.foot_behind_ankle
  low: 0.0
  high: 15.0
  reason: "[mm] how far the foot box reaches behind the ankle (heel behind it): 0 (ours, the paper's 'pastern' heel at the ankle) to a quarter of the 60 mm foot"
foot_side:
  key: robot.foot_side
  low: -1.0
  high: -0.5
  reason: "which side of the ankle line the 15 mm thickness lies: -1 behind, below the axis in the crouch (ours, P3a on the box) to -0.5 (a quarter of it in front); beyond, the crouch puts the shank's 20 mm box within 3.6 mm of the ground, at 0 on it, at +1 (thickness in front) 7.7 mm into it"
p3a_across:
  key: robot.p3a.0
  low: -20.0
  high: -10.0
  reason: "[mm] P3a across the foot, from the ankle axis: the paper's -15 (the thickness) +- 5 mm for a bracket on either face"
p3a_along:
  key: robot.p3a.1
  low: -10.0
  high: 5.0
  reason: "[mm] P3a along the foot, from the ankle: the paper's level with the ankle, 10 mm towards the toe to 5 mm behind"
fall_links:
  key: outcome.fall_links
  choices: [[trunk, actuator, thigh, shank], [trunk, actuator, thigh], [trunk, actuator]]
  reason: "which links touching the ground are a fall ('lands without falling down' names none): every link but the foot (ours), or a shank (knee) or also a thigh touching is still a landing"
