"""pure-courses."""
