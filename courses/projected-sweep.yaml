# yaml-language-server: $schema=../schemas/course.schema.json
# A projected disc (radius 0.3 m) sweeps back and forth across the hallway at 1.7 m/s,
# 5.4 m end to end (period 6.35 s). Wait until it has passed, then cross behind it.
name: projected-sweep
description: Cross the path of a projected disc sweeping back and forth at 1.7 m/s
arena: {min: [0, 0], max: [7, 10]}
start: {x: 2.0, y: 1.0, heading_deg: 90}
time_limit_s: 60
walls:
  - [[0, 0], [7, 0], [7, 10], [0, 10], [0, 0]]
hallways:
  - centerline: [[2.0, 0.3], [2.0, 9.7]]
    width: 1.2
    edges: tape
projected_obstacles:
  - shape: {circle: 0.3}
    path: [[0.8, 5.0], [6.2, 5.0]]
    speed_mps: 1.7
    motion: back_and_forth
    phase: 0.0
checkpoints:
  - [[1.4, 3.0], [2.6, 3.0]]
  - [[1.4, 7.0], [2.6, 7.0]]
route: [[2.0, 1.0], [2.0, 9.0]]
goal: {center: [2.0, 9.0], radius: 0.35}
finish: goal
