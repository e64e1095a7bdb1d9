# The paper's vehicle on ISO 8608 random roads: classes A-D at 20-90 km/h, the ride stage
# (qvm.stages.ride; docs/ride.md) next to the paper's bump study, which runs as in
# config/config.yaml (read first) so that ride/summary.md can set the two rankings side by side.
# The lift-off tyre's Sobol indices come from 7168 x 20 simulated runs of 200 s (3e10 run-steps,
# ~9 ns each with the ride metrics in the loop: a few minutes on two cores).
#   snakemake -j2 --configfile config/studies/lajqi2012_ride.yaml
study: lajqi2012_ride
ride:
  classes: [A, B, C, D]          # geometric-mean G_d(n0): 16, 64, 256, 1024 e-6 m^3
  speeds_kmh: [20, 40, 60, 72, 90]
  band: [0.011, 2.83]            # [cycles/m]
  waviness: 2.0
  n_base: 1024                   # N (D + 2) = 7168 spectral evaluations per class and speed
  metrics: [rms_weighted_body_acc, dlc, rms_travel]
  time_domain:
    duration: 200.0              # [s]: about 1-2 % sampling error of an RMS (ride/summary.md, 1 sigma)
    road_length: 5000.0          # [m] = 90 km/h x 200 s
    seed: 7
    settle: null                 # the vehicle's settling time, 3.9 s
    tire_models: [linear, liftoff]
  sobol_time_domain:             # the lift-off tyre's Sobol indices, by simulation
    tire_models: [liftoff]
    duration: null               # time_domain.duration: 200 s, 1-2 % sampling error per run (1 sigma)
    chunk_size: 2048             # parameter sets per job (x 4 classes): 4 jobs per speed
