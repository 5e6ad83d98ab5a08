# yaml-language-server: $schema=../schemas/cohort.schema.json
# Cohort file (pure_courses/cohort.py; format in cohorts/README.md). Six able-bodied novices,
# three women and three men, inside the published ranges (50-79 kg, 1.60-1.78 m). Torso ROM is
# sagittal (forward + backward) in degrees, strength the maximum hip torque in N m: assumed
# values around the able-bodied ~35 deg / ~70 N m of SPEC.md 6.1 (the study does not give them).
name: novice-abi
description: six able-bodied novices (three women, three men), HACS-3 tuned per participant
individuals:
  - {id: abi-f1, sex: female, age_y: 23, mass_kg: 52, height_m: 1.61, group: able_bodied, experience: novice, torso_rom_deg: 37, torso_strength_nm: 58, seed: 101}
  - {id: abi-f2, sex: female, age_y: 27, mass_kg: 58, height_m: 1.65, group: able_bodied, experience: novice, torso_rom_deg: 35, torso_strength_nm: 62, seed: 102}
  - {id: abi-f3, sex: female, age_y: 31, mass_kg: 64, height_m: 1.68, group: able_bodied, experience: novice, torso_rom_deg: 34, torso_strength_nm: 64, seed: 103}
  - {id: abi-m1, sex: male, age_y: 22, mass_kg: 66, height_m: 1.72, group: able_bodied, experience: novice, torso_rom_deg: 35, torso_strength_nm: 70, seed: 104}
  - {id: abi-m2, sex: male, age_y: 26, mass_kg: 72, height_m: 1.75, group: able_bodied, experience: novice, torso_rom_deg: 34, torso_strength_nm: 72, seed: 105}
  - {id: abi-m3, sex: male, age_y: 34, mass_kg: 78, height_m: 1.78, group: able_bodied, experience: novice, torso_rom_deg: 33, torso_strength_nm: 75, seed: 106}
