# The space `python -m pipeline.optimize` searches: one row per parameter, its config key, its range and
# why. The paper fixes all of these but the pulleys (and those on a 30 mm box); every range is OUR CHOICE.
# Pulleys and wire ends are given from their joint (`origin`), so the space follows the robot's links.
# Narrow or widen it on the command line, e.g. `search.tension.high=15`, or drop a row: `~search.kd_flight`.
x_h: {key: design.x_h, origin: hip.x, low: -45.0, high: 45.0,
      reason: "P1a anywhere across the thigh and its 30 mm lever (robot.lever); the paper's box is 0..30"}
y_h: {key: design.y_h, origin: hip.y, low: 0.0, high: 30.0,
      reason: "P1a on the trunk's side of the hip, as far as the lever reaches (the paper's box)"}
x_k: {key: design.x_k, origin: knee.x, low: -40.0, high: 40.0,
      reason: "P2a anywhere across the shank and its lever; the paper's box is -15..15"}
y_k: {key: design.y_k, origin: knee.y, low: 0.0, high: 30.0,
      reason: "P2a on the thigh's side of the knee, as far as the lever reaches (the paper's box)"}
p0a_x: {key: robot.p0a.0, low: -30.0, high: -11.5, moves: [robot.actuator_center.0],
        reason: "the actuator (and its wire exit P0a) from flush against the trunk's back to 18.5 mm behind it"}
p0a_y: {key: robot.p0a.1, low: -100.0, high: -48.0, moves: [robot.actuator_center.1],
        reason: "the actuator (48 mm tall, P0a at its lower face) anywhere along the trunk's 125 mm"}
p3a_x: {key: robot.p3a.0, low: -30.0, high: 0.0,
        reason: "the wire's end behind the ankle's axis, up to 15 mm beyond the foot's 15 mm thickness"}
p3a_y: {key: robot.p3a.1, low: -30.0, high: 15.0,
        reason: "the wire's end up to half the foot along it, or 15 mm up the shank's side of the ankle"}
crouch_hip: {key: robot.crouch_deg.0, low: 90.0, high: 135.0, moves: [robot.stop_upper_deg.0],
             reason: "the crouch is the folding stop (Section 3.1 starts there): +-15-30 deg around 120"}
crouch_knee: {key: robot.crouch_deg.1, low: -130.0, high: -70.0, moves: [robot.stop_lower_deg.1],
              reason: "+-30 deg around -100: shallower stores less of the wire's work, deeper folds the links"}
crouch_ankle: {key: robot.crouch_deg.2, low: 110.0, high: 160.0, moves: [robot.stop_upper_deg.2],
               reason: "-30/+20 deg around 140: the foot from steeply tilted to nearly folded on the shank"}
foot_length: {key: robot.foot.width, low: 40.0, high: 100.0, scales: [robot.foot.mass],
              reason: "a 40-100 mm foot of the same section: its mass scales with its length (17 g at 60 mm)"}
foot_behind_ankle: {key: robot.foot_behind_ankle, low: 0.0, high: 20.0,
                    reason: "a heel up to 20 mm behind the ankle: where the ankle sits on the foot"}
tension: {key: actuator.tension, low: 5.0, high: 19.8,
          reason: "the CDUJ6 (6 mm bore, 28.3 mm2) at 0.18-0.7 MPa, 0.7 its maximum working pressure; the paper uses 10 N"}
kp_flight: {key: robot.kp_flight, low: 0.001, high: 1.0, log: true,
            reason: "a landing PD after lift-off, 0.1x-100x the paper's Kp_l (a builder's servo can hold more)"}
kd_flight: {key: robot.kd_flight, low: 0.0001, high: 0.1, log: true,
            reason: "its damping, 0.1x-100x the paper's Kd_l"}
