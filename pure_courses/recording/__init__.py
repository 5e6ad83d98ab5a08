"""Recording a run's inputs and re-simulating it (above the loop and the policies):
:mod:`pure_courses.recording.record` and the ``replay`` policy
(:mod:`pure_courses.recording.replay`)."""
