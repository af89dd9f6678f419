# The pulley regions at 5 mm (OUR CHOICE): 7^4 = 2,401 designs, one calibration trial (the paper's 658
# successes at 1.5 mm are 8.1 at this density).
x_h: ${jw.pulleys:x_h}   # the robot's pulley regions (conf/robot) in Sigma0; for the paper's robot
y_h: ${jw.pulleys:y_h}   # [0, 30], [-125, -95], [-15, 15] and [-238.75, -208.75] mm
x_k: ${jw.pulleys:x_k}
y_k: ${jw.pulleys:y_k}
step: 5.0
