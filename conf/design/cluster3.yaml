# Table 2, Cluster 3 means [mm] on the links (Table 1's robot: 24.3, -97.3, 8.6, -223.75)
x_h: 24.3
y_h: ${jw.hip:27.7}
x_k: 8.6
y_k: ${jw.knee:15.0}
