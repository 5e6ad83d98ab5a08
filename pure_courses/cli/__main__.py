"""``python -m pure_courses.cli``: the ``pure-courses`` command."""

from pure_courses.cli import run

run()
