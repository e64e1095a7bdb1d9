# Bad vehicle file: a list of parameters, not a mapping.
- 55227
- 5230
- 201441
- 295
- 39
