# The tiny size of the documentation's snippets (tests/test_docs.py): layered after a snippet's own
# config files, it sets sizes only, so a snippet's study name and vehicle stay its own.
# One speed (the one the snippets read), both tyre models, N = 16 (192 runs per tyre model), 6 s.
speeds_kmh: [20]
tire_models: [linear, liftoff]
simulation: {dt: 0.001, duration: 6.0}
verification: {amplitude: 0.1, omega: 2.0, duration: 1.0}
oat: {speed_kmh: 20}
sobol: {n_base: 16, seed: 7, bootstrap: 20, timeseries_rate_hz: 50}
figures: {dpi: 50}
