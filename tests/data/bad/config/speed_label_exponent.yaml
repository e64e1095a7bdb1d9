# Bad study config: a speed whose file label is written with an exponent (1e-05).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [0.00001, 10]
simulation: {duration: 12.0}
