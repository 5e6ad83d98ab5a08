# yaml-language-server: $schema=../schemas/profile.schema.json
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: mwcu-experienced
description: "Manual wheelchair user practised on PURE: reduced trunk range, quick and precise."
group: manual_wheelchair_user         # able_bodied | manual_wheelchair_user
experience: experienced               # novice | experienced
mass_kg: 65
height_m: 1.72
torso:
  lean_forward_deg: 16             # sagittal ROM = forward + backward = 26 deg
  lean_backward_deg: 10
  lean_side_deg: 11
  max_torque_nm: 56
  max_lean_rate_deg_s: 50
  twist_deg: 32
  twist_rate_deg_s: 75
reaction_delay_s: 0.20
neuromuscular: {kp_nm_per_rad: 500, kd_nm_s_per_rad: 70}
cruise_speed_mps: 1
noise: {lean_deg: 0.2}
sensitivities: {nu_p: 0.6, nu_i: 0.15, nu: 0.55, nu_z: 0.9}
