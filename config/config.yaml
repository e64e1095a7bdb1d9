# The paper's study (Lajqi et al. 2012): Table 1 vehicle, Table 2 road, Table 3 ranges.
# Keys, units and bounds: qvm/schemas/config.schema.yaml.
study: lajqi2012
vehicle: config/vehicles/lajqi2012.yaml

road:
  length: 27.78          # [m]
  bumps:                 # Table 2: [m]
    - {start: 11.11, length: 1.39, height: 0.05}
    - {start: 23.61, length: 1.39, height: 0.10}

speeds_kmh: [10, 20, 40]

# tyre contact: linear (the paper) and liftoff (the tyre only pushes; docs/design.md, section 3)
tire_models: [linear, liftoff]

simulation:
  dt: 0.001              # [s]
  duration: 12.0         # [s]

verification:            # z_r = 0.1 sin(2 t), Figs 5-6
  amplitude: 0.1         # [m]
  omega: 2.0             # [rad/s]
  duration: 20.0         # [s]

oat:
  speed_kmh: [10, 20, 40] # Figs 12-14 at each speed (the paper's at 10 km/h keep its names)

sobol:
  n_base: 1024           # N, a power of two: N (2D + 2) = 12288 runs per speed
  second_order: true
  seed: 20120901
  bootstrap: 500
  bootstrap_seed: 8608
  confidence: 0.95
  chunk_size: 65536      # samples per job (its memory is bounded by a batch within the job)
  timeseries_rate_hz: 50 # [Hz]
  metrics: [peak_body_acc, rms_body_acc, peak_tire_force, peak_dlc, min_tire_force, max_travel, contact_loss_s]

figures:
  dpi: 120
