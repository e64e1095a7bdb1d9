# Bad study config: 12288 Sobol chunks per speed (part ids have four digits: at most 9999).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
sobol: {n_base: 1024, chunk_size: 1}
