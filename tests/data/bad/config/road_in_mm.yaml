# Bad study config: its road profile is in millimetres (a unit slip: an error in a study).
study: bad
vehicle: config/vehicles/lajqi2012.yaml
speeds_kmh: [10, 20]
oat: {speed_kmh: 10}
road: {type: csv, path: tests/data/bad/implausible/road_in_mm.csv}
