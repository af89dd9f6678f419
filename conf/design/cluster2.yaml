# Table 2, Cluster 2 means [mm] on the links (Table 1's robot: 13.4, -97.2, -5.5, -220.85)
x_h: 13.4
y_h: ${jw.hip:27.8}
x_k: -5.5
y_k: ${jw.knee:17.9}
