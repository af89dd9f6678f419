# Section 4 run forwards: python -m pipeline.design [overrides] (docs/robot.md, "Section 4 as a procedure").
defaults:
  - procedure_schema
  - robot: paper
  - actuator: cdu_j6
  - tendon: wire
  - sim: mujoco            # the fast engine
  - outcome: paper
  - design: cluster1
  - grid: coarse           # the grid whose best the candidates are set beside
  - executor: local
  - robust: default
  - _self_

chunk_size: 1000
cache_dir: ${oc.env:JUMPWIRE_CACHE,.cache/jumpwire}

hydra:
  run:
    dir: outputs/design/${now:%Y-%m-%d}/${now:%H-%M-%S}_${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [cache_dir, executor.address]
