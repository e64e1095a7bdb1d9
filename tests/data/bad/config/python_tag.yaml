# Bad study config: a !!python tag.
study: !!python/object/apply:os.getcwd []
vehicle: config/vehicles/lajqi2012.yaml
