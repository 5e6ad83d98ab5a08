# Typed attributes for the compiled build (Cython reads this beside sensors.py; Python ignores it).
cdef class Biquad:
    cdef public double a1, a2, b0, b1, b2, x1, x2, y1, y2

cdef class Sensors:
    cdef public object _gauss, _noise, config
    cdef public bint _on, tared
    cdef public int _tare_n
    cdef public double _tare_sum_f, _tare_sum_l, dt
    cdef public Biquad _tes_f, _tes_l
    cdef public double phi_dot_f, phi_dot_l, psi, psi_dot, tare_f, tare_l, tau_p_f, tau_p_l
    cdef public double theta_dot_f, theta_dot_l, theta_f, theta_l, torso_yaw

