# Broken on purpose: the top level is a list, not a mapping
- name: test_quad
- mass_kg: 2.0
