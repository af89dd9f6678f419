# Pulley positions [mm], Sigma0 with the robot standing straight (Section 3.1), placed on their links: x across
# the link, the heights from the joints (${jw.hip:h}: h mm above the hip), so a design is the same place on any
# robot's links. Default: the mean of the paper's Cluster 1 (Table 2: (25.7, -102.5, -5.6, -217.85) on Table 1's
# robot, hip at -125, knee at -238.75). Other files here hold the other Table 2 means.
x_h: 25.7
y_h: ${jw.hip:22.5}
x_k: -5.6
y_k: ${jw.knee:20.9}
