x_h: 24.3     # Table 2, Cluster 3 means [mm]
y_h: -97.3
x_k: 8.6
y_k: -223.75
