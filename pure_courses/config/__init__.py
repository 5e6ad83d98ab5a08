"""One configuration layer for every file a user writes (courses, rider profiles, batch specs,
key scripts, policy files, recordings, drivetrain parameters).

:mod:`~pure_courses.config.reader` parses YAML/JSON within bounds and keeps every key's line;
:mod:`~pure_courses.config.base` holds the model base class and the one error vocabulary; one
module per file kind declares its pydantic models. Submodules are imported on use, so
``import pure_courses.config`` stays cheap.
"""
