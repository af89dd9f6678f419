# The paper's box at 15 mm (OUR CHOICE): 3^4 = 81 designs, corners and centres, for tests.
x_h: [0.0, 30.0]
y_h: [-125.0, -95.0]
x_k: [-15.0, 15.0]
y_k: [-238.75, -208.75]
step: 15.0
