# Typed attributes for the compiled build (Cython reads this beside torso.py; Python ignores it).
cdef class TorsoLayer:
    cdef public object _buf, desired, params
    cdef public Py_ssize_t _head
    cdef public double _dt, delta, delta_dot, ref_f, ref_l
    cdef public double tau_R_active_f, tau_R_active_l, tau_R_f, tau_R_l

    cpdef set_targets(self, double lean_f, double lean_l, double twist)
    cpdef (double, double) _hip(
        self, double ref, double theta, double zeta, double zeta_dot, double lo, double hi
    )
