# Typed attributes for the compiled build (Cython reads this beside sim.py; Python ignores it).
from pure_courses.loop.closed_loop cimport ClosedLoop


cdef class Simulation:
    cdef public object config, course, profile, policy, world, observers, perception
    cdef public object _frame_obs, _pre_step, _goal, target, _v, events, result
    cdef public ClosedLoop loop
    cdef public long seed, step_index, _clearance_every, _rider_every
    cdef public double _fall, _time_limit, t, clearance
    cdef public bint _indicators, _stop_requested
