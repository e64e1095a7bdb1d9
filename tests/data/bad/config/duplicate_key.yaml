# Bad study config: 'simulation' twice (YAML would keep the last silently).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
simulation: {dt: 0.001}
speeds_kmh: [10, 20]
simulation: {duration: 12.0}
