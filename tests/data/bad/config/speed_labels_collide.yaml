# Bad study config: two speeds that share the file label v12.5 (6 significant digits).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [12.5, 12.5000001]
