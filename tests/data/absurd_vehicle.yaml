# An absurd vehicle file: valid values (positive, finite) whose products overflow (k_s 1e300 N/m).
name: absurd vehicle
source: tests/data
parameters: {k_s: 1.0e+300, c_d: 5230, k_t: 201441, m_s: 295, m_u: 39}
