# yaml-language-server: $schema=../schemas/course.schema.json
# 90-degree left turn in a taped hallway 0.9 m wide: 3.1 m up, turn, 3.3 m west.
# The corner is mitred, so the free width is 0.9 m through the turn too.
name: turn-left-0.9
description: 90 deg left turn in a taped hallway 0.9 m wide
arena: {min: [0, 0], max: [6, 6]}
start: {x: 4.5, y: 0.9, heading_deg: 90}
time_limit_s: 75
walls:
  - [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
hallways:
  - centerline: [[4.5, 0.3], [4.5, 4.0], [0.5, 4.0]]
    width: 0.9
    edges: tape
checkpoints:
  - [[4.05, 2.4], [4.95, 2.4]]     # first leg
  - [[2.6, 3.55], [2.6, 4.45]]     # after the turn
route: [[4.5, 0.9], [4.5, 4.0], [1.2, 4.0]]
goal: {center: [1.2, 4.0], radius: 0.35}
finish: goal
