# yaml-language-server: $schema=../schemas/course.schema.json
# Composite indoor course: leave room A through a 0.9 m doorway, ride up a 1.2 m walled
# corridor, turn right, enter room B through a second 0.9 m doorway, go round a cabinet
# (south of it, past a taped wet-floor patch) and stop at the goal.
#
#   y=10 +----------------------------------+------------------+
#        |                                  |  room B          |
#   8.1  |  +-------------------------------+                  |
#        |  |  corridor, 1.2 m            door B  [cabinet]  G |
#   6.9  |  |  +----------------------------+                  |
#        |  |  |                            |       (wet)      |
#   y=4  +--+D-+---------+                  +------------------+
#        |  room A       |                     D: door A, S: start, G: goal
#        |  S ->         |
#   y=0  +---------------+-------------------------------------+
#       x=0 2.4 3.6     x=6                x=8               x=12
name: indoor
description: Doorway, walled corridor with a right turn, second doorway, cabinet to go round
arena: {min: [0, 0], max: [12, 10]}
start: {x: 1.2, y: 2.0, heading_deg: 0}
time_limit_s: 120
walls:
  - [[0, 0], [12, 0], [12, 10], [0, 10], [0, 0]]   # outer walls
  - [[0, 4], [2.55, 4]]                            # room A, west of door A
  - [[3.45, 4], [6, 4], [6, 0]]                    # room A, east of door A
  - [[12, 4], [8, 4], [8, 7.05]]                   # room B, south wall and west wall below door B
  - [[8, 7.95], [8, 10]]                           # room B, west wall above door B
hallways:
  - centerline: [[3.0, 4.0], [3.0, 7.5], [8.0, 7.5]]   # corridor from door A to door B
    width: 1.2
    edges: wall
static_obstacles:
  - {shape: box, center: [9.8, 7.5], size: [0.6, 1.0], edges: wall}   # cabinet
  - {shape: circle, center: [10.8, 5.0], radius: 0.4, edges: tape}    # wet floor, keep off
checkpoints:
  - [[2.55, 4.0], [3.45, 4.0]]   # door A
  - [[3.6, 6.9], [2.4, 8.1]]     # corridor corner (inner to outer mitre vertex)
  - [[8.0, 7.05], [8.0, 7.95]]   # door B
route: [[1.2, 2.0], [3.0, 2.0], [3.0, 7.5], [8.7, 7.5], [9.2, 6.3], [10.4, 6.3], [11.0, 7.5]]
goal: {center: [11.0, 7.5], radius: 0.35}
finish: goal
