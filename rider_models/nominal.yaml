# yaml-language-server: $schema=../schemas/profile.schema.json
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: nominal
description: "Nominal tuning rider of SPEC.md §5.1 (60 kg, 1.80 m); generous range of motion."
group: able_bodied                    # able_bodied | manual_wheelchair_user
experience: experienced               # novice | experienced
mass_kg: 60
height_m: 1.80
torso:
  lean_forward_deg: 22             # sagittal ROM = forward + backward = 35 deg
  lean_backward_deg: 13
  lean_side_deg: 15
  max_torque_nm: 70
  max_lean_rate_deg_s: 60
  twist_deg: 40
  twist_rate_deg_s: 90
reaction_delay_s: 0.15
neuromuscular: {kp_nm_per_rad: 600, kd_nm_s_per_rad: 80}
cruise_speed_mps: 1.1
noise: {lean_deg: 0.2}
sensitivities: {nu_p: 0.6, nu_i: 0.1, nu: 0.5, nu_z: 0.9}

# Optional keys, omitted here so their defaults apply (README.md):
#   tau_p_ref_nm: derived = min(torso.max_torque_nm, m_R g l_R sin(lean_forward)),
#     m_R = 0.678 mass_kg, l_R = 0.626 * 0.288 height_m  -> 48.5 N m for this rider
#   under torso:  twist_time_constant_s: 0.25   soft_limit_stiffness_nm_per_rad: 3000
