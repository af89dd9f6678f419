# A stronger constant-tension actuator for conf/robot/scaled.yaml (docs/robot.md): the wire's work must lift
# 1.5^3 the mass 1.5 times as high over 1.5 times the wire travel, so T x 1.5^3. OUR CHOICE, no data sheet.
tension: 33.75       # [N]
stroke_limit: false
stroke: 45.0         # [mm] the scaled robot's travel
bore: null           # no cylinder chosen: a build sheet gives no supply pressure
max_pressure: null
