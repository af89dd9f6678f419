# The robot of Table 1 and Sections 2-3. Sizes: width x depth x height [mm], mass [g]. Every attachment is
# given on its own link (docs/robot.md), so changing a length moves what sits on that link.
name: paper
# For trunk, thigh and shank `height` is the link length along its axis (l1, l2, l3);
# the foot's `width` (60 mm) is its length l4 along the axis and its `height` (15 mm) its thickness.
trunk: {width: 10.0, depth: 20.0, height: 125.0, mass: 17.0}      # Table 1
thigh: {width: 30.0, depth: 20.0, height: 113.75, mass: 25.0}     # Table 1
shank: {width: 20.0, depth: 20.0, height: 81.25, mass: 15.0}      # Table 1
foot: {width: 60.0, depth: 20.0, height: 15.0, mass: 17.0}        # Table 1
actuator: {width: 13.0, depth: 20.0, height: 48.0, mass: 28.0}    # Table 1 (SMC CDUJ6-30DM)
# OUR CHOICE: the actuator is rigidly mounted behind the trunk, its wire exit (P0a) at the middle of
# its lower face: centre = P0a + (0, height/2). The paper gives only P0a.
actuator_center: [-11.5, -54.0]
p0a: [-11.5, -78.0]          # Section 3.1: origin of the pulling force, fixed on the trunk
p3a: [-15.0, 0.0]            # Section 3.1's (-15, -320), from the ankle (0, -320): the wire end on the foot, 15 mm
                             # behind the ankle's axis and level with it (a corner of the foot box below; it stays put
                             # when the box moves)
# Where the pulleys may sit, from their link's proximal joint (x forward, y towards the trunk): Section 3.1's
# box, 0 <= x_h <= 30, -125 <= y_h <= -95 (the hip at -125) and -15 <= x_k <= 15, -238.75 <= y_k <= -208.75
# (the knee at -238.75): 30 mm levers on the trunk's side of each joint. The grids sweep these regions.
thigh_pulley: {x: [0.0, 30.0], y: [0.0, 30.0]}
shank_pulley: {x: [-15.0, 15.0], y: [0.0, 30.0]}
lever: 30.0                  # [mm] OUR CHOICE: an attachment may sit this far outside its link's box (the paper's
                             # pulley regions reach 30 mm past the joints)
# OUR CHOICE, the foot box relative to the ankle (Table 1 gives only 60 x 15 mm; pipeline/model/robot.py):
# the paper's height is measured at the heel ("pastern", the ankle's region) and its toe is on the foot's
# axis l4 from the ankle (Section 4), and P3a sits 15 mm (the thickness) behind the axis level with the
# ankle: so the ankle at the box's back end, the thickness behind the axis, P3a at the box's corner.
# The text does not say more (we have no dimensioned figure); conf/unknowns/plausible.yaml varies both.
foot_behind_ankle: 0.0       # [mm] how far the foot box reaches behind the ankle along the foot (0: heel under the ankle)
foot_side: -1.0              # which side of the ankle line the 15 mm thickness lies: -1 behind (X < 0 at theta = 0, below the axis in the crouch), +1 in front (the axis on the sole), 0 centred
crouch_deg: [120.0, -100.0, 140.0]   # Section 3.1: joint angles before lift-off
# Joint stops [deg]. The crouch angles are the stops on the folding side (Section 3.1 starts there;
# without them the wire folds the ankle through the foot). OUR CHOICE: the opposite stops at the
# straight leg (theta = 0: hip and ankle cannot pass it, the knee cannot hyperextend).
stop_lower_deg: [0.0, -100.0, 0.0]
stop_upper_deg: [120.0, 0.0, 140.0]
kp: 0.01     # Section 3.1: Kp_l [Nm/rad], holds the crouch after lift-off
kd: 0.001    # Section 3.1: Kd_l [Nm/(rad/s)]
kp_flight: null   # the PD after lift-off: null = kp, kd throughout (Section 3.1 uses one pair for both)
kd_flight: null
