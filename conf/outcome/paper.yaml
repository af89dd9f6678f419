# What counts as lift-off, landing and falling. Section 3.1 gives only the 200 mm threshold and
# "lifts off and lands without falling down"; every other number here is OUR CHOICE.
height_threshold: 200.0   # [mm] Section 3.1: jump height min(max heel, max toe) must exceed it
contact_distance: 0.5     # [mm] the foot counts as on the ground while within 0.5 mm of it: with 0 a 1 ms step bounces it
                          # off numerically and ends the push-off early (docs/physics.md#contact-distance)
liftoff_timeout: 0.5      # [s] no lift-off by then: the outcome is no_liftoff
settle_speed: 0.02        # [m/s] after touch-down, "settled" = every link CoM slower than this ...
settle_time: 0.1          # [s] ... continuously for this long, with only the foot on the ground
unstable_speed: 50.0      # [m/s] any link faster than this is a numerical blow-up
unstable_penetration: 10.0  # [mm] a contact deeper than this is a numerical blow-up
# OUR CHOICE: the links whose ground contact is a fall ("lands without falling down", Section 3.1, names
# none): every link but the foot. trunk and actuator are one rigid body, so both or neither.
fall_links: [trunk, actuator, thigh, shank]
