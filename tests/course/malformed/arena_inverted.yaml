# malformed: arena max below min
name: arena-inverted
description: 90 deg turn in a narrow taped hallway (valid except for one fault)
arena: {min: [0, 0], max: [6, -6]}
start: {x: 1.0, y: 0.6, heading_deg: 90}
time_limit_s: 60
walls:
  - [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
tape: []
hallways:
  - centerline: [[1.0, 0.3], [1.0, 4.0], [5.0, 4.0]]
    width: 0.6
    edges: tape
static_obstacles:
  - {shape: box, center: [3.0, 2.0], size: [0.4, 0.4], edges: wall}
projected_obstacles:
  - shape: {circle: 0.3}
    path: [[2.5, 4.0], [2.5, 1.5]]
    speed_mps: 1.7
    motion: back_and_forth
    phase: 0.0
indicators:
  - {center: [1.0, 5.0], diameter: 1.2, threshold_mps: 1.4}
checkpoints:
  - [[0.7, 2.0], [1.3, 2.0]]
route: [[1.0, 0.6], [1.0, 4.0], [4.6, 4.0]]
goal: {center: [4.6, 4.0], radius: 0.35}
finish: goal
