model: eq1_flipped   # Eq. (1) with its sign flipped (= wire forces in absolute link angles)
