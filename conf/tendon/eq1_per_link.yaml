model: eq1_per_link  # Eq. (1) read as per-link torques, mapped to joint torques (= -wire)
