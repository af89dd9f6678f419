# The pulley regions at 15 mm (OUR CHOICE): 3^4 = 81 designs, corners and centres, for tests.
x_h: ${jw.pulleys:x_h}   # the robot's pulley regions (conf/robot) in Sigma0; for the paper's robot
y_h: ${jw.pulleys:y_h}   # [0, 30], [-125, -95], [-15, 15] and [-238.75, -208.75] mm
x_k: ${jw.pulleys:x_k}
y_k: ${jw.pulleys:y_k}
step: 15.0
