# Bad study config: its road profile has a height of 1e300 m.
study: bad
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [10]
oat: {speed_kmh: 10}
road: {type: csv, path: tests/data/bad/road/huge_height.csv}
