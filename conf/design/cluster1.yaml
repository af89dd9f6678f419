# Pulley positions [mm], Sigma0 with the robot standing straight (Section 3.1). Default: the mean of
# the paper's Cluster 1 (Table 2). Other files here hold the other Table 2 means.
x_h: 25.7
y_h: -102.5
x_k: -5.6
y_k: -217.85
