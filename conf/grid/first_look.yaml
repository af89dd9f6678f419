# `make smoke`'s grid: 3^4 = 81 designs at the paper's 1.5 mm step (OUR CHOICE), a corner of the paper's box
# where its successes are in MuJoCo, so that a first look shows every stage at work (successes, clusters,
# ensembles with successes, recordings of successful jumps). On the paper grid in MuJoCo all 166 successes lie
# on or next to the box's upper y_h edge (-95 mm), and its most reliable design is (24, -95, 1.5, -213.25 mm)
# (docs/results.md, docs/robust.md): this box surrounds that design, one step to each side where the paper's
# box allows it (y_h stops at its upper edge). Its numbers are for the paper's robot (conf/robot/paper.yaml),
# and a box chosen where the answer is says nothing about the rest of the grid: `grid=paper` does.
x_h: [22.5, 25.5]
y_h: [-98.0, -95.0]
x_k: [0.0, 3.0]
y_k: [-214.75, -211.75]
step: 1.5
