# Bad study config: an alias (refused in config files: none of their keys needs one).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: &s [10, 20]
oat: {speed_kmh: 10}
screening: {morris: {speeds_kmh: *s}}
