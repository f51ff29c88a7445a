# Broken on purpose: phase on the start waypoint, unknown waypoint key
name: test_hop
switch_threshold_m: 0.2
waypoints:
  - {position_m: [0, 0, 0], phase: ground}
  - {position_m: [0, 0, 2], phase: ascent, time_hnt_s: 3.0}
  - {position_m: [5, 0, 2], phase: forward, speed_hint_m_s: 2.0}
  - {position_m: [5, 0, 0]}
