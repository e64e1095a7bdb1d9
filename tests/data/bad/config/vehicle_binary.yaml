# Bad study config: its vehicle file is not text.
study: bad
vehicle: tests/data/bad/vehicle/binary.yaml
