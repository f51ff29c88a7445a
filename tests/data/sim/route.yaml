# Short four-phase route for the engine integration test: up 2 m, forward 8 m, down 2 m.
name: sim_test_route
switch_threshold_m: 0.3
waypoints:
  - {position_m: [0, 0, 0]}
  - {position_m: [0, 0, 2], phase: ascent}
  - {position_m: [8, 0, 2], phase: forward, speed_hint_m_s: 3.0}
  - {position_m: [8, 0, 0], phase: descent}
