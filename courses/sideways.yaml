# yaml-language-server: $schema=../schemas/course.schema.json
# Sideways translation: face north the whole way and move 6 m east (to the rider's right)
# along a taped hallway, 1.2 m wide. route_heading: hold keeps the start heading.
name: sideways
description: Translate 6 m sideways (to the right) along a 1.2 m taped hallway, facing forward
arena: {min: [0, 0], max: [8, 4]}
start: {x: 1.0, y: 2.0, heading_deg: 90}
time_limit_s: 90
walls:
  - [[0, 0], [8, 0], [8, 4], [0, 4], [0, 0]]
hallways:
  - centerline: [[0.3, 2.0], [7.7, 2.0]]
    width: 1.2
    edges: tape
checkpoints:
  - [[3.0, 1.4], [3.0, 2.6]]
  - [[5.0, 1.4], [5.0, 2.6]]
route: [[1.0, 2.0], [7.0, 2.0]]
route_heading: hold
goal: {center: [7.0, 2.0], radius: 0.35}
finish: goal
