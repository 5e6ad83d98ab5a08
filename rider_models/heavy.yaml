# yaml-language-server: $schema=../schemas/profile.schema.json
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: heavy
description: "Heavy end of the robustness range (SPEC.md §5.1: 50-79 kg, 1.60-1.78 m)."
group: able_bodied                    # able_bodied | manual_wheelchair_user
experience: experienced               # novice | experienced
mass_kg: 79
height_m: 1.78
torso:
  lean_forward_deg: 22             # sagittal ROM = forward + backward = 35 deg
  lean_backward_deg: 13
  lean_side_deg: 15
  max_torque_nm: 75
  max_lean_rate_deg_s: 60
  twist_deg: 40
  twist_rate_deg_s: 90
reaction_delay_s: 0.18
neuromuscular: {kp_nm_per_rad: 700, kd_nm_s_per_rad: 95}
cruise_speed_mps: 1.1
noise: {lean_deg: 0.2}
sensitivities: {nu_p: 0.6, nu_i: 0.1, nu: 0.5, nu_z: 0.9}
