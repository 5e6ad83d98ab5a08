# yaml-language-server: $schema=../schemas/keys.schema.json
# Key script of the README's practice-mode pictures (simulated seconds), projected-sweep course:
# roll up to the disc's path, brake and wait while it sweeps past, then cross behind it.
- {t: 0.5, down: w}
- {t: 3.0, up: w}
- {t: 3.3, down: s}
- {t: 4.7, up: s}
- {t: 7.0, down: w}
- {t: 9.0, up: w}
- {t: 9.6, down: s}
- {t: 10.1, up: s}
