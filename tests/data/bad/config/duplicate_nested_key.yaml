# Bad study config: 'dt' twice inside simulation.
study: bad
vehicle: config/vehicles/lajqi2012.yaml
simulation:
  dt: 0.001
  duration: 12.0
  dt: 0.002
