# Bad study config: its vehicle file gives k_s in kN/m (a unit slip: an error in a study).
study: bad
vehicle: tests/data/bad/implausible/spring_in_kN_per_m.yaml
