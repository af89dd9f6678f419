# Section 3.1: the pulley regions (0 <= x_h <= 30, -125 <= y_h <= -95, -15 <= x_k <= 15, -238.75 <= y_k <= -208.75 mm
# for the paper's robot) at 1.5 mm intervals: 21^4 = 194,481 designs.
x_h: ${jw.pulleys:x_h}   # the robot's pulley regions (conf/robot) in Sigma0; for the paper's robot
y_h: ${jw.pulleys:y_h}   # [0, 30], [-125, -95], [-15, 15] and [-238.75, -208.75] mm
x_k: ${jw.pulleys:x_k}
y_k: ${jw.pulleys:y_k}
step: 1.5
