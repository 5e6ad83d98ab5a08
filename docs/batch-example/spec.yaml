# docs/batch-example: two riders, two schemes, one sweep (nu_p of HACS1), three seeds.
#   pure-courses batch docs/batch-example/spec.yaml --out docs/batch-example/results
courses: [../../courses/braking.yaml, ../../courses/slalom.yaml, ../../courses/turn-left-0.9.yaml]
riders: [nominal, mwcu-novice]
schemes:
  hacs1: {nu_p: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]}
  hics1: {}
seeds: 3
