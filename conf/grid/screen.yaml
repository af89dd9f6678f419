# The paper's box at 7.5 mm (OUR CHOICE): 5^4 = 625 designs, one sweep of the sensitivity screening.
x_h: [0.0, 30.0]
y_h: [-125.0, -95.0]
x_k: [-15.0, 15.0]
y_k: [-238.75, -208.75]
step: 7.5
