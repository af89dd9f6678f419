x_h: 14.0     # Table 2, Cluster 4 means [mm]
y_h: -100.4
x_k: 11.7
y_k: -215.25
