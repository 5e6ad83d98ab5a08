# Typed attributes for the compiled build (Cython reads this beside framerows.py; Python ignores it).
cimport cython


cdef class FrameRows:
    cdef public object sink, rows, full, events, red, red_changes, projected, projected_last
    cdef double[:, ::1] block
    cdef public Py_ssize_t n, count, chunk_rows, map_every, sens_every, block_rows
    cdef public double seen, sens_next
    cdef public bint track_projected, compiled

    @cython.locals(b="double[:, ::1]", i=Py_ssize_t)
    cpdef on_frame(self, f)
