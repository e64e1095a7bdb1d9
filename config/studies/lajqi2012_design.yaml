# The paper's vehicle, designed: comfort (ISO 2631-1 a_w) against road holding (DLC) within a
# suspension-travel limit, over spring rate and damping, (1) on an ISO 8608 class C road at the
# worst case over 20-90 km/h (spectral route, exact), (2) on the paper's bumps at its speeds with
# the lift-off tyre (time domain). The rest of the paper's study runs as in config/config.yaml,
# with a smaller Sobol design (N = 256) to keep the study quick.
# Run: snakemake -j2 --configfile config/studies/lajqi2012_design.yaml
study: lajqi2012_design

sobol:
  n_base: 256

optimize:
  population: 40
  generations: 60
  seed: 20120901
  problems:
    iso_c:
      objectives: [rms_weighted_body_acc, dlc]
      vary: [k_s, c_d]
      constraints: ["rms_travel<=0.012"]   # [m] RMS suspension travel
      road: "iso8608:C"                    # G_d(n0) = 256e-6 m^3, w = 2, band 0.011-2.83 cycles/m
      speeds_kmh: [20, 40, 60, 72, 90]
      tire: linear
    bumps_liftoff:
      objectives: [rms_weighted_body_acc, dlc]
      vary: [k_s, c_d]
      constraints: ["max_travel<=0.12"]    # [m] peak suspension travel
      road: study                          # the paper's bumps (Table 2)
      speeds_kmh: [10, 20, 40]
      tire: liftoff
