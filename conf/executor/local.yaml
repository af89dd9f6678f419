kind: local      # joblib's process pool on this machine
n_jobs: -1       # all cores
