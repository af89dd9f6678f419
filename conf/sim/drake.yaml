# Engine and integration settings for Drake (`sim=drake`), the held-out engine: the search never runs it,
# `optimize.verify` checks a winner in it (pipeline/sim/engine/drake_engine.py and docs/engines.md describe
# the model). None of these numbers is in the paper: all are OUR CHOICE. The same keys as sim/pybullet.yaml,
# plus the Drake-only block `drake`.
engine: drake
dt: 0.001             # [s] the discrete plant's time step, as for the other engines
max_time: 2.0         # [s] hard end of a simulated jump
gravity: 9.81         # [m/s^2]
friction: 0.8         # Coulomb mu of every ground contact (Drake's discrete solvers know one mu: static = dynamic)
restitution: 0.0      # unused: Drake's contact has no restitution coefficient (dissipation below)
solver_iterations: 100  # unused: Drake's discrete solvers iterate to their own tolerances
max_joint_velocity: 1000.0  # [rad/s] unused: Drake does not clamp joint velocities
slider_mass: 1.0e-6   # [kg] unused: a massless PlanarJoint keeps the trunk in the plane
early_stop: true      # stop as soon as the outcome is decided (docs/physics.md#outcome-rules)
drake:
  # The numbers behind each choice: benchmarks/drake_settings.py, docs/engines.md ("Drake's settings").
  # OUR CHOICE sap: Drake's convex discrete solver (its recommended one). The joint stops are SAP
  # constraints and hold to 0.0006 deg, the crouch stands still (CoM drift 0.002 mm in 1 s); tamsi models
  # stops and ground as penalty springs that let the wire drive the joints 37 deg through their stops and
  # the robot sink 15 mm; lagged and similar hold the stops too but drift more standing (0.015 mm,
  # 0.004 mm) and move the cluster heights by 3-11 mm between themselves and sap at 1 ms.
  solver: sap
  # OUR CHOICE point: every box collides through its four in-plane corners (a box's contact with the
  # ground is at its corners). hydroelastic (compliant boxes on a rigid half space, modulus and mesh
  # below) gave cluster 1 a 1 mm hop where every other setting and engine gives ~150 mm.
  contact: point
  # [N/m] OUR CHOICE 1e8: as rigid as SAP lets a contact be. SAP caps a contact's stiffness where it would
  # act faster than the time step ("near rigid"), so at 1 ms 1e6, 1e7 and 1e8 give the same jumps; at
  # 0.25 ms 1e8 sinks the standing robot 0.1 um against 0.6 um for 1e6.
  stiffness: 1.0e8
  # [s] OUR CHOICE 0: no dissipation beyond SAP's own near-rigid regularisation (a linear Kelvin-Voigt
  # time constant; 1 ms changed the cluster heights by up to 8 mm, cluster 4 from fell to too_low).
  relaxation_time: 0.0
  # [s/m] Hunt-Crossley dissipation: only tamsi, lagged and similar read it. OUR CHOICE 10: d v ~ 1 at
  # a 0.1 m/s impact, strongly damped, in the spirit of restitution 0 in the other engines.
  dissipation: 10.0
  # contact=hydroelastic only, OUR CHOICE: the boxes' hydroelastic modulus [Pa] (stiff, as the ground is
  # rigid) and the resolution hint of their pressure-field mesh [m].
  hydroelastic_modulus: 1.0e8
  resolution: 0.01
