# The paper grid's design of highest p_low in MuJoCo under robust=default (docs/robust.md: 49/128 runs,
# p 0.38 [0.30, 0.47]): on the box's upper y_h edge, 30 mm above the hip (Table 1's robot: 24, -95, 1.5, -213.25).
x_h: 24.0
y_h: ${jw.hip:30.0}
x_k: 1.5
y_k: ${jw.knee:25.5}
