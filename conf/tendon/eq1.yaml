model: eq1           # the paper's Eq. (1) literally, applied as hip/knee/ankle torques
