# Engine and integration settings for ODE (`sim=ode`), the engine the paper used (ODE through PyODE;
# pipeline/sim/engine/ode_engine.py and docs/engines.md describe the model). None of these numbers is in the paper: all are
# OUR CHOICE. The same keys as sim/pybullet.yaml, plus the ODE-only block `ode`.
engine: ode
dt: 0.001             # [s] as for pybullet and MuJoCo; a stop hit at w rad/s is passed by up to w x dt first
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2] along ODE's -y (ODE's x-y plane is our x-z plane)
friction: 0.8         # Coulomb mu of every ground contact (ODE's friction pyramid, ContactApprox1, along x)
restitution: 0.0      # no bounce; > 0 switches on ODE's ContactBounce with this coefficient
solver_iterations: 100  # unused: world.step (dWorldStep) is ODE's direct LCP solver, not the iterative quickStep
max_joint_velocity: 1000.0  # [rad/s] unused: ODE does not clamp joint velocities
slider_mass: 1.0e-6   # [kg] unused: a massless Plane2D joint keeps the trunk in the plane
early_stop: true      # stop as soon as the outcome is decided (docs/physics.md#outcome-rules)
ode:
  # ERP = fraction of a joint's/contact's position error corrected per step. OUR CHOICE 0.2 everywhere:
  # ODE's default; heights hardly move with it (docs/engines.md, "ODE's settings"), and a larger ERP throws
  # joints back off their stops harder.
  erp: 0.2            # world ERP: the hinges' and the Plane2D joint's drift
  stop_erp: 0.2       # hip, knee, ankle stops
  contact_erp: 0.2    # ground contacts (ContactSoftERP)
  # CFM = constraint softness (force-to-violation compliance). OUR CHOICE 1e-9 (ODE's default 1e-5 dates
  # from single precision): rigid for this 102 g robot (CFM/dt = 1e-6 against J M^-1 J^T ~ 10..1e4) yet
  # well conditioned in double precision (docs/engines.md, "ODE's settings").
  cfm: 1.0e-9         # world CFM: hinges and the Plane2D joint
  stop_cfm: 1.0e-9    # hip, knee, ankle stops
  contact_cfm: 1.0e-9 # ground contacts (ContactSoftCFM)
  # [rad] OUR CHOICE: ODE's stops sit this far inside robot.stop_lower/upper. ODE enforces a stop only once
  # the angle reaches it; in the crouch (on three stops) round-off puts an angle 1e-14 inside and the wire
  # drives the ankle 0.4 deg through in the first step. 1e-6 rad (6e-5 deg) removes that.
  stop_margin: 1.0e-6
  # [m] OUR CHOICE 0: ODE's surface layer lets contacts sink this deep uncorrected (anti-jitter); the foot
  # rests still without it (tests/test_engines.py), so the ground stays where it is.
  contact_surface_layer: 0.0
  max_contacts: 4     # per box and step: a box on a plane yields at most its 4 lowest corners anyway
  bounce_vel: 0.01    # [m/s] only with restitution > 0: impacts slower than this do not bounce (ODE's bounce_vel)
