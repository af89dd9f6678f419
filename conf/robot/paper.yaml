# The robot of Table 1 and Sections 2-3. Sizes: width x depth x height [mm], mass [g].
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
p3a: [-15.0, -320.0]         # Section 3.1: wire end on the foot (a corner of the foot box)
crouch_deg: [120.0, -100.0, 140.0]   # Section 3.1: joint angles before lift-off
# Joint stops [deg]. The crouch angles are the stops on the folding side (Section 3.1 starts there;
# without them the wire folds the ankle through the foot). OUR CHOICE: the opposite stops at the
# straight leg (theta = 0: hip and ankle cannot pass it, the knee cannot hyperextend).
stop_lower_deg: [0.0, -100.0, 0.0]
stop_upper_deg: [120.0, 0.0, 140.0]
kp: 0.01     # Section 3.1: Kp_l [Nm/rad], holds the crouch after lift-off
kd: 0.001    # Section 3.1: Kd_l [Nm/(rad/s)]
