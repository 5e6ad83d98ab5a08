# Two riders, two schemes, one sensitivity sweep per scheme, two seeds (docs/batch-example).
courses: [courses/braking.yaml, courses/slalom.yaml]
riders: [rider_models/nominal.yaml, rider_models/mwcu-novice.yaml]
schemes:
  hacs1: {nu_p: [0.0, 0.3, 0.6, 0.9]}
  hics1: {nu: [0.0, 0.3, 0.6, 0.9]}
seeds: 2
