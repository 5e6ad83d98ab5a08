# Malformed on purpose: a list, not a mapping
- name: mwcu-novice
- mass_kg: 63
