# Malformed on purpose: nothing but this comment
