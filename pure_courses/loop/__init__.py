"""The loop: one control period (:mod:`pure_courses.loop.closed_loop`) and the fixed-step
simulation emitting frames (:mod:`pure_courses.loop.sim`); :mod:`pure_courses.loop.perception`
is what it tells the rider's policy each decision."""
