# The middle of the robot's pulley regions (conf/robot), in Sigma0: a design for any robot, e.g.
# `python -m pipeline.jump robot=scaled actuator=strong design=middle`.
x_h: ${jw.middle:x_h}
y_h: ${jw.middle:y_h}
x_k: ${jw.middle:x_k}
y_k: ${jw.middle:y_k}
