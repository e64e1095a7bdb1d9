# A vehicle file without ranges: valid for qvm simulate, not for a study (no OAT, no Sobol).
name: Lajqi 2012 vehicle without ranges
source: tests/data
parameters: {k_s: 55227, c_d: 5230, k_t: 201441, m_s: 295, m_u: 39}
