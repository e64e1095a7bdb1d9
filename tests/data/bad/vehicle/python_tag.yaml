# Bad vehicle file: a !!python tag.
name: !!python/name:os.system
parameters: {k_s: 55227, c_d: 5230, k_t: 201441, m_s: 295, m_u: 39}
