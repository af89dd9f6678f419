# Table 2, Cluster 4 means [mm] on the links (Table 1's robot: 14.0, -100.4, 11.7, -215.25)
x_h: 14.0
y_h: ${jw.hip:24.6}
x_k: 11.7
y_k: ${jw.knee:23.5}
