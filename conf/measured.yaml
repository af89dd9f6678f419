# Measured reliabilities that build sheets quote (python -m pipeline.build). A record's numbers are quoted
# only for a robot whose composed config (robot, design, actuator, tendon, outcome, robust, sim.dt) equals
# the one its `overrides` compose from conf/build.yaml; every other robot's sheet says "not measured".
winner_seed0:
  source: "python -m pipeline.optimize, seed 0: the winner re-run on 256 fresh members per engine (docs/optimize.md)"
  overrides: ["+optimized=best"]
  engines:
    mujoco: {successes: 232, runs: 256}
    pybullet: {successes: 233, runs: 256}
    ode: {successes: 239, runs: 256}
    drake: {successes: 84, runs: 256}   # held out from the search (docs/engines.md)
winner_seed0_builder:
  source: "python -m pipeline.margin optimized=best robust=builder margin.runs=512, seed 1, the builder's tolerances at s = 1 (docs/robust.md)"
  overrides: ["+optimized=best", "robust=builder"]
  engines:
    mujoco: {successes: 293, runs: 512}
    pybullet: {successes: 265, runs: 512}
    ode: {successes: 279, runs: 512}
builder_seed0:
  source: "python -m pipeline.margin optimized=builder margin.runs=512, seed 1, the builder's tolerances at s = 1 (docs/optimize.md)"
  overrides: ["+optimized=builder", "robust=builder"]
  engines:
    mujoco: {successes: 489, runs: 512}
    pybullet: {successes: 479, runs: 512}
    ode: {successes: 500, runs: 512}
    drake: {successes: 440, runs: 512}   # held out from the search
builder_stroke30:
  source: "python -m pipeline.margin optimized=builder_stroke30 margin.runs=512, seed 1, the builder's tolerances at s = 1 (docs/optimize.md)"
  overrides: ["+optimized=builder_stroke30", "robust=builder"]
  engines:
    mujoco: {successes: 476, runs: 512}
    pybullet: {successes: 467, runs: 512}
    ode: {successes: 493, runs: 512}
    drake: {successes: 361, runs: 512}   # held out from the search
