# The paper's vehicle on three roads, a study dimension (qvm.stages.roads; workflow/rules/roads.smk):
# the paper's bumps (Table 2) and generated ISO 8608 roads of class B and C, at the paper's speeds
# with the paper's 12 s runs, the paper's study once per road; the roads compared in
# results/lajqi2012_roads/roads/.
#   snakemake -j2 --configfile config/studies/lajqi2012_roads.yaml
# Each road's study: results/lajqi2012_roads_<road>/ (paper, iso_b, iso_c).
study: lajqi2012_roads
roads:
  paper:                         # Table 2 of the paper: the bumps of config/config.yaml
    length: 27.78                # [m]
    bumps:
      - {start: 11.11, length: 1.39, height: 0.05}
      - {start: 23.61, length: 1.39, height: 0.10}
  # ISO 8608 roads of 150 m: 40 km/h x 12 s = 133 m, so no run reaches the end (a generated
  # road repeats itself there). One seed for both: class C is class B twice as high, so the
  # linear model's indices are the same on both (a scaled output has the same Sobol indices)
  # and what changes between them is the lift-off tyre and the contact measures.
  iso_b: {type: iso8608, class: B, length: 150, seed: 7}     # G_d(n0) = 64e-6 m^3
  iso_c: {type: iso8608, class: C, length: 150, seed: 7}     # G_d(n0) = 256e-6 m^3
sobol:
  n_base: 256                    # N (2D + 2) = 3072 runs per speed, tyre and road: a few minutes
  timeseries_rate_hz: 0          # no stored series (the comparison reads the metrics)
