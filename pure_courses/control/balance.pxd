# Typed attributes for the compiled build (Cython reads this beside balance.py; Python ignores it).
cdef class BalancePlane:
    cdef public object design, phi_dot_ref, pi, scheme
    cdef public bint _pi_on
    cdef public double _a_th, _a_thd, _b, _dt, _ki, _kp, _limit
    cdef public double e, integral, k3_hat, phi_dot_c, tau, tau_e, tau_r

    cpdef double update(
        self, double theta, double theta_dot, double phi_dot, double tau_tilde, bint saturated=*
    )
