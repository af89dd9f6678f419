# An example of your own robot (docs/robot.md): the paper's robot scaled by 1.5 in every length, built of
# the same ABS (masses x 1.5^3), with the same crouch and stops. Run it with a stronger actuator:
#   python -m pipeline robot=scaled actuator=strong
# ALL NUMBERS ARE OUR CHOICE (the scaling of conf/robot/paper.yaml).
name: scaled
trunk: {width: 15.0, depth: 30.0, height: 187.5, mass: 57.375}
thigh: {width: 45.0, depth: 30.0, height: 170.625, mass: 84.375}
shank: {width: 30.0, depth: 30.0, height: 121.875, mass: 50.625}
foot: {width: 90.0, depth: 30.0, height: 22.5, mass: 57.375}
actuator: {width: 19.5, depth: 30.0, height: 72.0, mass: 94.5}
actuator_center: [-17.25, -81.0]
p0a: [-17.25, -117.0]        # on the trunk (Sigma0)
p3a: [-22.5, 0.0]            # from the ankle: the foot box's corner, as the paper's
thigh_pulley: {x: [0.0, 45.0], y: [0.0, 45.0]}     # from the hip
shank_pulley: {x: [-22.5, 22.5], y: [0.0, 45.0]}   # from the knee
lever: 45.0
foot_behind_ankle: 0.0
foot_side: -1.0
crouch_deg: [120.0, -100.0, 140.0]
stop_lower_deg: [0.0, -100.0, 0.0]
stop_upper_deg: [120.0, 0.0, 140.0]
# A PD as small against this robot as the paper's against its own: gains x 1.5^4 (torque ~ m g l) and
# x 1.5^4.5 (a time scale ~ sqrt(l / g) more)
kp: 0.050625
kd: 0.0062
kp_flight: null
kd_flight: null
