# Bad study config: 14336 time-domain ride Sobol chunks per speed (part ids have four digits).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
ride: {classes: [C], n_base: 2048, sobol_time_domain: {chunk_size: 1}}
