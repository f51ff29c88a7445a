# Benchmark scenario for tools/bench_control_model while the shipped vehicles are being made:
# the engine's test octorotor (tests/data/sim/vehicle.yaml, 400 kg, coaxial X, 8 rotors) on the
# common four-phase route, control model, 1 kHz physics, 500 Hz time series.
name: bench_four_phase
vehicle: vehicle.yaml
route: ../../../routes/four_phase.yaml
controller: {type: pid_lookahead, params: {}}
aero: {type: rpm, params: {}}
initial: {position_m: [0, 0, 0], velocity_m_s: [0, 0, 0], attitude_rpy_rad: [0, 0, 0], omega_body_rad_s: [0, 0, 0], rotors_at_hover: true}
constraint: {type: none}
time: {dt_s: 0.001, control_dt_s: 0.0, record_dt_s: 0.002, t_end_s: 120}
stop: {on_route_complete: true, settle_time_s: 2.0}
metrics: []
output: {timeseries: true, report: false, plots: false}
