# Engine and integration settings for MuJoCo (`sim=mujoco`). None of these numbers is in the paper:
# all are OUR CHOICE. The same keys as sim/pybullet.yaml, plus the MuJoCo-only block `mujoco`.
engine: mujoco
dt: 0.001             # [s] as for pybullet; MuJoCo raises the stiff contact/limit time constant to >= 2 dt
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2]
friction: 0.8         # Coulomb mu between links and ground (MuJoCo takes the max of the two geoms; both 0.8)
restitution: 0.0      # no bounce; MuJoCo has no restitution (critically damped contacts), must be 0
solver_iterations: 100  # MuJoCo's Newton solver iterations (its default is 100)
max_joint_velocity: 1000.0  # [rad/s] unused: MuJoCo does not clamp joint velocities
slider_mass: 1.0e-6   # [kg] unused: the x, z sliders and the pitch hinge sit in the trunk body, massless
early_stop: true      # stop as soon as the outcome is decided (docs/physics.md#outcome-rules)
mujoco:
  # "Euler" is MuJoCo's semi-implicit Euler, as pybullet and ODE step. With tendon=wire the PD of Section
  # 3.1 runs as MuJoCo position actuators, whose damping "implicitfast" would integrate implicitly (unlike
  # the other engines); Euler applies it explicitly, exactly like the Python torques of the other models.
  # "RK4" costs four force evaluations a step and lands further from the dt -> 0 result (docs/engines.md).
  integrator: Euler
  # Contacts AND joint limits: solref = (time constant [s], damping ratio). MuJoCo's default 0.02 s lets
  # the stops overshoot by many degrees; null = 2 dt, the stiffest MuJoCo integrates safely, so stops and
  # ground become rigid as dt -> 0 as in pybullet. A number fixes it (raised to >= 2 dt).
  solref_timeconst: null
  solref_dampratio: 1.0          # critical damping: no bounce off the ground or the stops
  # solimp = (d0, dwidth, width, midpoint, power): near-hard, the default lets 5-10 % through as penetration
  solimp: [0.99, 0.999, 0.001, 0.5, 2.0]
  # [rad] a limit constraint is active only while dist < margin; with 0 a joint starting on its stop (the
  # crouch) is unconstrained for one step and the wire drives it 0.4 deg through.
  limit_margin: 1.0e-6
  cone: pyramidal                # MuJoCo's default friction cone approximation
  detect_margin: 0.001           # [m] ground contacts listed within this distance, force only on contact
  solver_tolerance: 1.0e-10      # Newton solver tolerance (MuJoCo's default 1e-8)
  # The solver starts each step from the unconstrained acceleration, not from the last step's solution:
  # a step then depends on (time, qpos, qvel) alone, so tendon=wire can run designs in batches and re-run
  # blocks with results independent of either, at no measurable cost (docs/performance.md). true = MuJoCo's
  # default, for tendon=eq1* only.
  warmstart: false
  # Speed (docs/performance.md measures each; benchmarks/mujoco_physics_check.py compares outcomes): the
  # three below leave every number bit-identical.
  # OUR CHOICE: explicit contact pairs between the ground and each robot box, with the parameters
  # MuJoCo would mix from the two geoms, and no dynamic collision (contype/conaffinity 0): the broad
  # phase is skipped and the contacts are the same, in the same order. The links never collide with
  # each other (they did not before either).
  ground_pairs: true
  # OUR CHOICE: MuJoCo stages for features this model has none of (no springs, passive dampers,
  # equality constraints, joint friction loss; one robot = one constraint island); MJCF <flag> names.
  disable: [spring, damper, equality, frictionloss, island]
  # OUR CHOICE: off. MuJoCo's built-in profiler (mjData.timer) reads the clock ~30 times a step when
  # the bindings' default timer callback is installed; a process-wide switch, timing only.
  profiler: false
