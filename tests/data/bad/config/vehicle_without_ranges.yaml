# Bad study config: a vehicle file without ranges (OAT and Sobol vary each parameter over its range).
study: bad
vehicle: tests/data/vehicle_no_ranges.yaml
