# `robust=builder`: the tolerances of a person building the robot with a laser cutter or a 3D printer, a
# kitchen scale and a protractor (docs/robust.md, "Builder tolerances"). Every range is OUR CHOICE, with its
# reason; the sampling settings are the default group's. The existing factors keep their Sobol block, the
# masses and the crouch are blocks of their own, so `robust=default` members stay as they were.
defaults:
  - default
  - _self_
pulley_tol: 1.0       # [mm] +- per pulley coordinate: a hand-drilled or printed seat is good to about 1 mm
wire_end_tol: 1.0     # [mm] +- per coordinate of P0a and P3a: the wire's ends are crimped or knotted, the same 1 mm
tension_rel: 0.10     # +- 10 % wire tension: a pressure regulator read off its gauge, or a spring's rate as sold
friction: [0.4, 1.2]  # ground mu: from a smooth printed foot on a lab floor to rubber on a mat (nominal 0.8 the middle)
mass_rel: 0.10        # +- 10 % of each link's mass, each on its own: printed infill and glue weighed on a kitchen
                      # scale; the trunk with its actuator is one body (the catalogue part's mass is known, the
                      # link's CoM is kept: the material varies, not the shape)
crouch_tol: 1.0       # [deg] +- each crouch angle, its folding stop with it: a stop set with a protractor
dt_factors: [1, 2, 4] # the timestep dt, dt/2, dt/4: the robust group's two levels and one finer, so a robot that
                      # holds only at a coarse step is not an answer (balanced over the members)
