# The paper's box at 3 mm (OUR CHOICE): 11^4 = 14,641 designs, for `make demo`.
x_h: [0.0, 30.0]
y_h: [-125.0, -95.0]
x_k: [-15.0, 15.0]
y_k: [-238.75, -208.75]
step: 3.0
