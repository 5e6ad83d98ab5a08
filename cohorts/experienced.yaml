# yaml-language-server: $schema=../schemas/cohort.schema.json
# Cohort file (pure_courses/cohort.py; format in cohorts/README.md). The two experienced pilot
# riders of the published study (more than five hours on PURE). Sex of the wheelchair user is
# not stated there (assumed male); ROM and strength are the shipped profiles' (nominal and
# mwcu-experienced): the study reports only that the wheelchair user's ROM was smaller.
name: experienced
description: the two experienced pilot riders (able-bodied man; manual wheelchair user)
individuals:
  - {id: pilot-ab, sex: male, age_y: 30, mass_kg: 60, height_m: 1.80, group: able_bodied, experience: experienced, torso_rom_deg: 35, torso_strength_nm: 70, seed: 1}
  - {id: pilot-mwcu, sex: male, age_y: 47, mass_kg: 63, height_m: 1.74, group: manual_wheelchair_user, experience: experienced, torso_rom_deg: 26, torso_strength_nm: 56, seed: 2}
