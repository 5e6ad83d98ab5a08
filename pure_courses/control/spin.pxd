# Typed attributes for the compiled build (Cython reads this beside spin.py; Python ignores it).
cdef class SpinControl:
    cdef public object design
    cdef public double nu_z, tau_z

    cpdef double update(self, double torso_yaw, double psi, double psi_dot)
