# yaml-language-server: $schema=../schemas/course.schema.json
# Braking test (SPEC §7): accelerate along a 2.4 m x 4.8 m taped lane until the indicator
# disc turns red (speed above 1.4 m/s), then brake to rest without leaving the lane.
# The start sits 0.5 m inside the near end (room to roll back as the ballbot tips forward),
# leaving 4.07 m of lane ahead of the 0.23 m footprint.
name: braking
description: Braking test - speed up in a 2.4 m x 4.8 m taped lane until the light turns red, then stop inside it
arena: {min: [0, 0], max: [4.4, 8.2]}
start: {x: 2.2, y: 2.0, heading_deg: 90}
time_limit_s: 30
walls:
  - [[0, 0], [4.4, 0], [4.4, 8.2], [0, 8.2], [0, 0]]
tape:
  - [[1.0, 1.5], [3.4, 1.5], [3.4, 6.3], [1.0, 6.3], [1.0, 1.5]]   # the lane, 2.4 m x 4.8 m
indicators:
  - {center: [2.2, 7.1], diameter: 1.2, threshold_mps: 1.4}       # ahead of the lane's far end
checkpoints:
  - [[1.0, 3.0], [3.4, 3.0]]                                      # 1 m into the run
route: [[2.2, 2.0], [2.2, 5.8]]
goal: {center: [2.2, 5.0], radius: 0.9}   # the stopping zone; the run ends at rest after red
finish: stop_after_indicator
scoring:
  braking_lane_m: 4.8
  stop_speed_mps: 0.05
