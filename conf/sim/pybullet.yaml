# Engine and integration settings. None of these numbers is in the paper: all are OUR CHOICE,
# and the report lists them beside every result.
engine: pybullet
dt: 0.001             # [s] the largest step whose heights have converged; 2 ms breaks the push-off (docs/physics.md#timestep)
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2]
friction: 0.8         # Coulomb mu between links and ground (the ground is 1.0; Bullet multiplies)
restitution: 0.0      # no bounce (the ground is 1.0; Bullet multiplies)
solver_iterations: 100  # Bullet's default is 50
max_joint_velocity: 1000.0  # [rad/s] Bullet clamps at 100 by default, which the push-off exceeds
slider_mass: 1.0e-6   # [kg] mass Bullet needs on each of the two massless planar sliders
early_stop: true      # stop as soon as the outcome is decided (docs/physics.md#outcome-rules)
