"""The paper's published numbers (Section 3.2, Table 2), for comparison and for test designs."""

from __future__ import annotations

SOLUTIONS = 658  # successful designs on the 1.5 mm grid
CLUSTER_SIZES = {1: 273, 2: 165, 3: 126, 4: 93}
CLUSTER_MEANS = {  # Table 2, (x_h, y_h, x_k, y_k) [mm]
    1: (25.7, -102.5, -5.6, -217.85),
    2: (13.4, -97.2, -5.5, -220.85),
    3: (24.3, -97.3, 8.6, -223.75),
    4: (14.0, -100.4, 11.7, -215.25),
}
CLUSTER_SDS = {  # Table 2 standard deviations [mm]
    1: (3.2, 4.6, 4.8, 4.3),
    2: (4.5, 2.9, 3.5, 2.2),
    3: (3.6, 2.5, 4.3, 2.3),
    4: (5.9, 4.6, 3.0, 5.9),
}
