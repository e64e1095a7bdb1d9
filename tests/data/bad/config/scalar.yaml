# Bad study config: a single string, not a mapping.
just a sentence
