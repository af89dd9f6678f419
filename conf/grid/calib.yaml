# The paper's box at 5 mm (OUR CHOICE): 7^4 = 2,401 designs, one calibration trial (the paper's 658
# successes at 1.5 mm are 8.1 at this density).
x_h: [0.0, 30.0]
y_h: [-125.0, -95.0]
x_k: [-15.0, 15.0]
y_k: [-238.75, -208.75]
step: 5.0
