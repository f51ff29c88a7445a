# Broken on purpose: a single waypoint
name: test_hop
switch_threshold_m: 0.2
waypoints:
  - {position_m: [0, 0, 0]}
