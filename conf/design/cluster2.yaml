x_h: 13.4     # Table 2, Cluster 2 means [mm]
y_h: -97.2
x_k: -5.5
y_k: -220.85
