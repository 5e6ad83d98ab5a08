# yaml-language-server: $schema=../schemas/course.schema.json
# 90-degree right turn in a taped hallway 0.6 m wide (extreme narrow): 3.1 m up, turn, 3.3 m east.
# The corner is mitred, so the free width is 0.6 m through the turn too.
name: turn-right-0.6
description: 90 deg right turn in a taped hallway 0.6 m wide (extreme narrow)
arena: {min: [0, 0], max: [6, 6]}
start: {x: 1.5, y: 0.9, heading_deg: 90}
time_limit_s: 90
walls:
  - [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
hallways:
  - centerline: [[1.5, 0.3], [1.5, 4.0], [5.5, 4.0]]
    width: 0.6
    edges: tape
checkpoints:
  - [[1.2, 2.4], [1.8, 2.4]]     # first leg
  - [[3.4, 3.7], [3.4, 4.3]]     # after the turn
route: [[1.5, 0.9], [1.5, 4.0], [4.8, 4.0]]
goal: {center: [4.8, 4.0], radius: 0.35}
finish: goal
