# The whole study: `python -m pipeline [overrides]` (docs/sweep.md).
defaults:
  - pipeline_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: pybullet
  - outcome: paper
  - design: cluster1
  - grid: paper
  - executor: local
  - robust: default
  - _self_

chunk_size: 1000                       # designs per cached chunk: ~5 s of work, little lost on a kill
cache_dir: ${oc.env:JUMPWIRE_CACHE,.cache/jumpwire}   # shared by every run (relative to the cwd)

hydra:
  callbacks:
    summary:
      _target_: pipeline.cli.multirun.MultirunSummary   # multirun: summary.csv across the jobs
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}_${hydra.job.override_dirname}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [cache_dir, executor.address]
