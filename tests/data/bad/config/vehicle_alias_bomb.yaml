# Bad study config: its vehicle file expands nested aliases.
study: bad
vehicle: tests/data/bad/vehicle/alias_bomb.yaml
