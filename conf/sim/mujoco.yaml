# Engine and integration settings for MuJoCo (`sim=mujoco`). None of these numbers is in the paper:
# all are OUR CHOICE. The same keys as sim/pybullet.yaml; MuJoCo-only settings (integrator, solref,
# solimp, friction cone, contact detection margin) are constants in pipeline/engine/mujoco_engine.py.
engine: mujoco
dt: 0.001             # [s] as for pybullet; MuJoCo raises the stiff contact/limit time constant to >= 2 dt
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2]
friction: 0.8         # Coulomb mu between links and ground (MuJoCo takes the max of the two geoms; both 0.8)
restitution: 0.0      # no bounce; MuJoCo has no restitution (critically damped contacts), must be 0
solver_iterations: 100  # MuJoCo's Newton solver iterations (its default is 100)
max_joint_velocity: 1000.0  # [rad/s] unused: MuJoCo does not clamp joint velocities
slider_mass: 1.0e-6   # [kg] unused: the x, z sliders and the pitch hinge sit in the trunk body, massless
early_stop: true      # stop as soon as the outcome is decided (see pipeline/jump.py)
