# Optuna calibration of the paper's unknowns against Table 2: python -m pipeline.calibrate
# The sweep's config (conf/pipeline.yaml) plus frame, unknowns and the two studies' settings.
defaults:
  - study_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: mujoco            # the fast engine: ~2 ms per design
  - outcome: paper
  - design: cluster1
  - grid: calib
  - executor: local
  - unknowns: plausible
  - _self_

chunk_size: 1000
cache_dir: ${oc.env:JUMPWIRE_CACHE,.cache/jumpwire}

hydra:
  run:
    # no time stamp: the same command finds its run directory again (calibrate resumes its study there)
    dir: outputs/calibrate/${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [cache_dir, executor.address, executor.n_jobs, calibrate.trials, calibrate.rerun, calibrate.top, calibrate.rerun_step, calibrate.second_engine]
