# yaml-language-server: $schema=../schemas/course.schema.json
# Straight ahead along an 8 m taped hallway, 1.2 m wide.
name: hallway-forward
description: Ride straight ahead along an 8 m taped hallway, 1.2 m wide
arena: {min: [0, 0], max: [3, 10]}
start: {x: 1.5, y: 1.0, heading_deg: 90}
time_limit_s: 60
walls:
  - [[0, 0], [3, 0], [3, 10], [0, 10], [0, 0]]
hallways:
  - centerline: [[1.5, 0.3], [1.5, 9.7]]
    width: 1.2
    edges: tape
checkpoints:
  - [[0.9, 3.5], [2.1, 3.5]]
  - [[0.9, 6.5], [2.1, 6.5]]
route: [[1.5, 1.0], [1.5, 9.0]]
goal: {center: [1.5, 9.0], radius: 0.35}
finish: goal
