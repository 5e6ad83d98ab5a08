# yaml-language-server: $schema=../../schemas/drivetrain.schema.json
# Nominal PURE-like drivetrain (SPEC.md §3.1). Estimates from public sources; SI units.
# Loaded by pure_courses.model.params.load_drivetrain() into a frozen Drivetrain dataclass.
ball_radius_m: 0.11363636363636363        # r: 2.0 m/s of travel at 17.6 rad/s of ball rate
ball_mass_kg: 3.6                         # m_S
ball_inertia_kgm2: 0.047                  # I_S, including reflected drive inertia
drivetrain_mass_kg: 30.0                  # m_D: drivetrain + seat
drivetrain_com_height_m: 0.20             # l_D above the ball centre
drivetrain_inertia_kgm2: 1.2              # I_D, pitch/roll about its COM
drivetrain_yaw_inertia_kgm2: 0.8          # I_Dz
seat_height_m: 0.42                       # h: hip/seat reference above the ball centre
contact_height_m: 0.15                    # z_c: where a wall pushes the shroud, above the ball centre
footprint_radius_m: 0.23                  # circle the device + rider occupies on the floor
wheel_zenith_deg: 45.0                    # alpha
wheel_azimuths_deg: [0.0, 120.0, 240.0]   # beta_i
wheel_radius_m: 0.0625                    # r_W
motor_torque_max_nm: 20.0                 # per-motor limit at the omniwheel
friction_viscous_nms: 0.5                 # b_v, on the ball-chassis relative rate
friction_coulomb_nm: 1.0                  # tau_c, smoothed with tanh(omega / omega_c)
friction_smoothing_rad_s: 0.05            # omega_c
rolling_resistance_nms: 0.2               # b_roll, on the ball rate
yaw_friction_nms: 2.0                     # b_z
max_ball_rate_rad_s: 17.6                 # phi_dot_max used by the hands-free schemes (2.0 m/s)
rider_yaw_radius_m: 0.15                  # radius of the cylinder that models the rider's yaw inertia
gravity_mps2: 9.81
