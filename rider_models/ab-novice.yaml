# yaml-language-server: $schema=../schemas/profile.schema.json
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: ab-novice
description: "Able-bodied first-time rider: full trunk control, slow and cautious on PURE."
group: able_bodied                    # able_bodied | manual_wheelchair_user
experience: novice                    # novice | experienced
mass_kg: 70
height_m: 1.75
torso:
  lean_forward_deg: 21             # sagittal ROM = forward + backward = 35 deg
  lean_backward_deg: 14
  lean_side_deg: 14
  max_torque_nm: 68
  max_lean_rate_deg_s: 45
  twist_deg: 40
  twist_rate_deg_s: 70
reaction_delay_s: 0.30
neuromuscular: {kp_nm_per_rad: 450, kd_nm_s_per_rad: 65}
cruise_speed_mps: 0.9
noise: {lean_deg: 0.4}
sensitivities: {nu_p: 0.5, nu_i: 0.05, nu: 0.4, nu_z: 0.7}
