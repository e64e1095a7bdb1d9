# Bad vehicle file: 'k_s' twice in parameters (the last would win silently).
name: bad vehicle
source: tests/data/bad
parameters: {k_s: 55227, c_d: 5230, k_t: 201441, m_s: 295, m_u: 39, k_s: 5522.7}
ranges:
  k_s: [35000, 120000]
  c_d: [1000, 8000]
  k_t: [120000, 320000]
  m_s: [200, 350]
  m_u: [30, 59]
