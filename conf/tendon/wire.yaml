model: wire          # tau = -T dL/dtheta: the energy-consistent torque of a constant-tension wire
