# Malformed on purpose: name given as a number
# Rider profile (SPEC.md §6.1); fields, units and ranges in rider_models/README.md.
name: 42
group: manual_wheelchair_user         # able_bodied | manual_wheelchair_user
experience: novice                    # novice | experienced
mass_kg: 63
height_m: 1.70
torso:
  lean_forward_deg: 16             # sagittal ROM = forward + backward = 25 deg
  lean_backward_deg: 9
  lean_side_deg: 10
  max_torque_nm: 55
  max_lean_rate_deg_s: 40
  twist_deg: 30
  twist_rate_deg_s: 60
reaction_delay_s: 0.30
neuromuscular: {kp_nm_per_rad: 400, kd_nm_s_per_rad: 60}
cruise_speed_mps: 0.9
noise: {lean_deg: 0.3}
sensitivities: {nu_p: 0.5, nu_i: 0.1, nu: 0.5, nu_z: 0.8}
