# Tiny study for the test suite: same model and road, few samples, short runs.
study: tiny
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [20, 40]
simulation: {dt: 0.001, duration: 6.0}
verification: {amplitude: 0.1, omega: 2.0, duration: 5.0}
oat: {speed_kmh: 20}
sobol:
  n_base: 64
  seed: 7
  bootstrap: 100
  chunk_size: 300
  timeseries_rate_hz: 50
  moment_free: true      # delta and PAWN: opt-in for users (slow at full N), exercised here
  delta_resamples: 10
  exceedance: [{metric: contact_loss_s, threshold: 0.1}]   # indicator indices, exercised here
screening: {morris: {trajectories: 4}}   # Morris screening, off by default, exercised here
figures: {dpi: 60}
