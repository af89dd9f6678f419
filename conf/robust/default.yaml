# The robust stage: every design that may succeed is simulated again and again, each run a full jump with
# its own physical parameters, drawn quasi-randomly (scrambled Sobol, seeded) within the ranges below.
# None of these ranges is in the paper: all are OUR CHOICE, each with its reason.
enabled: true
seed: 0
pulley_tol: 0.5       # [mm] +- per pulley coordinate: a workshop tolerance for drilled/printed pulley seats
tension_rel: 0.05     # +- 5 % wire tension: a constant-tension actuator (CDU) is set to a few percent
friction: [0.6, 1.0]  # ground mu: rubber/plastic foot on lab floors; nominal 0.8 is the middle
wire_end_tol: 0.5     # [mm] +- per coordinate of the wire's fixed ends P0a (actuator) and P3a (foot): the same workshop tolerance
# Timestep: a factor, runs at sim.dt / f for f in dt_factors, one more Sobol dimension picking each member's
# level (balanced: with 2 levels every 2 consecutive members hold one of each). OUR CHOICE: [1, 2], because
# p_success at dt and dt/2 does NOT agree within sampling noise (coarse grid, MuJoCo, 7 of 10 refined designs
# differ; docs/robust.md), so a p that holds for one dt is not an answer; dt/2 runs cost ~2x, and [1, 2] with
# first_runs 2 and refine_runs 128 keeps the stage within the 1.5x cost target (docs/robust.md). `robust=fixed_dt`
# is the study before dt became a factor (dt_factors [1] and that study's other settings): byte-identical results.
dt_factors: [1, 2]
p_min: 0.8            # robust: 95 % Wilson interval above 0.8 -- a builder wants at least 4 of 5 jumps to work
confidence: 0.95
first_runs: 2         # 0 of 2 already puts the interval below p_min (Wilson high 0.66): a design with p >= 0.8 is
                      # stopped there with probability <= 4 % (4 runs: <= 2.7 %), at half the runs (one per dt level)
round_runs: 4         # runs added per round while the interval straddles p_min (16/16 gives p_low 0.81)
max_runs: 64          # cap (Sobol balance: a power of two)
sequential: true      # false: every design entering gets max_runs (the reference the screening is tested against)
screen: true          # skip designs whose nominal run cannot succeed: no lift-off, degenerate, or a height outside
screen_below: 35.0    # [mm] threshold - 35 mm ... (measured with dt_factors [1, 2], docs/robust.md: every design with
screen_above: 60.0    # [mm] ... threshold + 60 mm)  a success had a nominal height of 177.6-232.8 mm (coarse grid)
refine: 10            # the 10 designs of highest p_low then get refine_runs runs: the recommended designs' p is
refine_runs: 128      # precise (+-0.08 at p 0.3; 64 per dt level), the few runs that selected them diluted (winner's
                      # curse); 256 would cost ~0.6-1.0x the nominal simulate stage on its own (docs/robust.md)
refine_rounds: 3      # refine again (up to 3 rounds) while the best designs by p_low include unrefined ones: the
                      # refined estimates fall back (winner's curse) and let designs decided on 10 runs rise to the top
chunk_size: 200       # designs per cached chunk: larger ones keep MuJoCo's 32 slots busy in the later rounds
tolerance_rhos: [0.0, 0.25, 0.5, 1.0, 2.0]   # [mm] pulley tolerances tried (0: exact pulleys, other factors drawn)
tolerance_runs: 32    # runs per rho (the same Sobol members scaled: common random numbers)
recordings: 6         # ensemble members recorded side by side for the best design
