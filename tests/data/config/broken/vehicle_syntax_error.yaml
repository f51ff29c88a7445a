# Broken on purpose: YAML syntax error (unclosed flow sequence)
name: test_quad
mass_kg: 2.0
inertia_kg_m2: [0.02, 0.02, 0.04
cg_m: [0, 0, 0]
