# yaml-language-server: $schema=../schemas/course.schema.json
# Slalom between four solid obstacles (circle, box, polygon, circle) 3 m apart on the lane's
# centre line, inside a 3 m wide taped lane. Each gap between an obstacle and the tape is
# at least 1.25 m; the gates make the rider pass left, right, left, right.
name: slalom
description: Slalom left-right-left-right round four solid obstacles in a 3 m taped lane
arena: {min: [0, 0], max: [4, 15.5]}
start: {x: 1.15, y: 1.0, heading_deg: 90}
time_limit_s: 120
walls:
  - [[0, 0], [4, 0], [4, 15.5], [0, 15.5], [0, 0]]
tape:
  - [[0.5, 0.3], [0.5, 15.2]]
  - [[3.5, 0.3], [3.5, 15.2]]
static_obstacles:
  - {shape: circle, center: [2.0, 3.0], radius: 0.2, edges: wall}
  - {shape: box, center: [2.0, 6.0], size: [0.4, 0.4], edges: wall}
  - {shape: polygon, points: [[2.0, 8.75], [2.25, 9.0], [2.0, 9.25], [1.75, 9.0]], edges: wall}
  - {shape: circle, center: [2.0, 12.0], radius: 0.2, edges: wall}
checkpoints:                  # from the tape to the obstacle, on the side to pass
  - [[0.5, 3.0], [1.8, 3.0]]
  - [[2.2, 6.0], [3.5, 6.0]]
  - [[0.5, 9.0], [1.75, 9.0]]
  - [[2.2, 12.0], [3.5, 12.0]]
route: [[1.15, 1.0], [1.15, 3.0], [2.85, 6.0], [1.15, 9.0], [2.85, 12.0], [2.0, 14.0]]
goal: {center: [2.0, 14.0], radius: 0.35}
finish: goal
