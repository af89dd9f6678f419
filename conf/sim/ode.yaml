# Engine and integration settings for ODE (`sim=ode`), the engine the paper used (ODE 0.16 through PyODE).
# None of these numbers is in the paper: all are OUR CHOICE. The same keys as sim/pybullet.yaml, plus
# the ODE-only block `ode` (pipeline/engine/ode_engine.py explains the model).
engine: ode
dt: 0.001             # [s] as for pybullet and MuJoCo
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2]
friction: 0.8         # Coulomb mu of every contact (pyramid, along x; z is held by the planar joint)
restitution: 0.0      # no bounce; > 0 switches on ODE's ContactBounce with this coefficient
solver_iterations: 100  # unused: dWorldStep is ODE's direct (Dantzig LCP) solver, not the iterative quickStep
max_joint_velocity: 1000.0  # [rad/s] unused: ODE does not clamp joint velocities
slider_mass: 1.0e-6   # [kg] unused: the trunk is held in the plane by a massless Plane2D joint
early_stop: true      # stop as soon as the outcome is decided (see pipeline/jump.py)
ode:
  erp: 0.2            # TBD
  cfm: 1.0e-9
  stop_erp: 0.2
  stop_cfm: 1.0e-9
  stop_margin: 1.0e-6
  contact_erp: 0.2
  contact_cfm: 1.0e-9
  contact_surface_layer: 0.0
  max_contacts: 4
  bounce_vel: 0.01
