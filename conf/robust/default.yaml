# The robust stage: every design that may succeed is simulated again and again, each run a full jump with
# its own physical parameters, drawn quasi-randomly (scrambled Sobol, seeded) within the ranges below.
# None of these ranges is in the paper: all are OUR CHOICE, each with its reason.
enabled: true
seed: 0
pulley_tol: 0.5       # [mm] +- per pulley coordinate: a workshop tolerance for drilled/printed pulley seats
tension_rel: 0.05     # +- 5 % wire tension: a constant-tension actuator (CDU) is set to a few percent
friction: [0.6, 1.0]  # ground mu: rubber/plastic foot on lab floors; nominal 0.8 is the middle
wire_end_tol: 0.5     # [mm] +- per coordinate of the wire's fixed ends P0a (actuator) and P3a (foot): the same workshop tolerance
# Timestep: a factor too, runs at sim.dt / f for f in dt_factors, balanced over the members. OUR CHOICE:
# [1, 2], because p_success at dt and at dt/2 differ by more than sampling noise (docs/robust.md), so a p
# that holds at one dt only is not an answer. `robust=fixed_dt` keeps every run at sim.dt.
dt_factors: [1, 2]
p_min: 0.8            # robust: 95 % Wilson interval above 0.8 -- a builder wants at least 4 of 5 jumps to work
confidence: 0.95
first_runs: 2         # 0 of 2 already puts the interval below p_min (Wilson high 0.66): a design with p >= 0.8 is
                      # stopped there with probability <= 4 % (4 runs: <= 2.7 %), at half the runs (one per dt level)
round_runs: 4         # runs added per round while the interval straddles p_min (16/16 gives p_low 0.81)
max_runs: 64          # cap (Sobol balance: a power of two)
sequential: true      # false: every design entering gets max_runs (the reference the screening is tested against)
screen: true          # skip designs whose nominal run cannot succeed: no lift-off, degenerate, or a height outside
screen_below: 35.0    # [mm] threshold - 35 mm ... threshold + 60 mm: wider than the nominal heights of every design
screen_above: 60.0    # [mm] with a successful run (docs/robust.md)
refine: 10            # the 10 designs of highest p_low then get refine_runs runs: the recommended designs' p is
refine_runs: 128      # precise (64 per dt level), the few runs that selected them diluted (winner's curse)
refine_rounds: 3      # refine again (up to 3 rounds) while the best designs by p_low include unrefined ones: the
                      # refined estimates fall back (winner's curse) and let designs decided on 10 runs rise to the top
chunk_size: 200       # designs per cached chunk: larger ones keep MuJoCo's 32 slots busy in the later rounds
tolerance_rhos: [0.0, 0.25, 0.5, 1.0, 2.0]   # [mm] pulley tolerances tried (0: exact pulleys, other factors drawn)
tolerance_runs: 32    # runs per rho (the same Sobol members scaled: common random numbers)
recordings: 6         # ensemble members recorded side by side for the best design
