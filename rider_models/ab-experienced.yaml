# yaml-language-server: $schema=../schemas/profile.schema.json
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: ab-experienced
description: "Able-bodied rider practised on PURE: fast reactions, brisk cruise."
group: able_bodied                    # able_bodied | manual_wheelchair_user
experience: experienced               # novice | experienced
mass_kg: 72
height_m: 1.76
torso:
  lean_forward_deg: 22             # sagittal ROM = forward + backward = 36 deg
  lean_backward_deg: 14
  lean_side_deg: 15
  max_torque_nm: 72
  max_lean_rate_deg_s: 60
  twist_deg: 45
  twist_rate_deg_s: 90
reaction_delay_s: 0.17
neuromuscular: {kp_nm_per_rad: 600, kd_nm_s_per_rad: 80}
cruise_speed_mps: 1.2
noise: {lean_deg: 0.2}
sensitivities: {nu_p: 0.7, nu_i: 0.15, nu: 0.6, nu_z: 0.9}
