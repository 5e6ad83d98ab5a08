# yaml-language-server: $schema=../schemas/cohort.schema.json
# Cohort file (pure_courses/cohort.py; format in cohorts/README.md). Six manual wheelchair users
# new to PURE, three women and three men, inside the published ranges (50-79 kg, 1.60-1.78 m).
# Torso ROM and strength: assumed values around the wheelchair users' ~25 deg / ~55 N m of
# SPEC.md 6.1 (the study does not give them).
name: novice-mwcu
description: six manual wheelchair users new to PURE (three women, three men), HACS-3 tuned
individuals:
  - {id: mwcu-f1, sex: female, age_y: 29, mass_kg: 51, height_m: 1.60, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 26, torso_strength_nm: 48, seed: 201}
  - {id: mwcu-f2, sex: female, age_y: 38, mass_kg: 57, height_m: 1.63, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 24, torso_strength_nm: 50, seed: 202}
  - {id: mwcu-f3, sex: female, age_y: 45, mass_kg: 62, height_m: 1.66, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 23, torso_strength_nm: 52, seed: 203}
  - {id: mwcu-m1, sex: male, age_y: 33, mass_kg: 65, height_m: 1.70, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 26, torso_strength_nm: 56, seed: 204}
  - {id: mwcu-m2, sex: male, age_y: 41, mass_kg: 71, height_m: 1.74, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 25, torso_strength_nm: 58, seed: 205}
  - {id: mwcu-m3, sex: male, age_y: 52, mass_kg: 77, height_m: 1.77, group: manual_wheelchair_user, experience: novice, torso_rom_deg: 24, torso_strength_nm: 60, seed: 206}
