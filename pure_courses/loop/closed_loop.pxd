# Typed attributes for the compiled build (Cython reads this beside closed_loop.py; Python ignores it).
# The components' own .pxd files make their attributes C-level reads here.
from pure_courses.control.balance cimport BalancePlane
from pure_courses.control.sensors cimport Sensors
from pure_courses.control.spin cimport SpinControl
from pure_courses.body.torso cimport TorsoLayer


cdef class ClosedLoop:
    cdef public object balance_design, config, model, motors, params, profile, wheels
    cdef public object x_f, x_l, yaw_design, yaw_model
    cdef public BalancePlane plane_f, plane_l
    cdef public Sensors sensors
    cdef public SpinControl spin
    cdef public TorsoLayer torso
    cdef public bint track_position
    cdef public long _steps
    cdef public double f_ext_f, f_ext_l, pos_x, pos_y, psi, psi_dot, r, sat_scale, t
    cdef public double tau_f, tau_l, tau_p_ref, tau_z
