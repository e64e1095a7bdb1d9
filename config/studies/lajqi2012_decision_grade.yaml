# The paper's study at the N that brings every S1 and ST half-width of a non-degenerate metric to
# 0.05 or below: summary.md of results/lajqi2012 ("The N that makes the indices decision-grade")
# sizes it from the widest half-width at N = 1024 (0.140, ST of k_s for contact_loss_s) as
# 1024 (1.35 x 0.140 / 0.05)^2 -> 16384. Everything else comes from config/config.yaml; time
# series off (at this N they would take about 16 GB).
study: lajqi2012_decision_grade
sobol: {n_base: 16384, timeseries_rate_hz: 0}
