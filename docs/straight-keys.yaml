# Key script of the README's end picture: hold W on turn-left-0.9 and never turn (simulated s).
- {t: 0.3, down: w}
- {t: 4.0, down: a}
- {t: 4.6, up: a}
