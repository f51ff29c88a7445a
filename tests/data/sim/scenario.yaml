# Engine integration test: the test octorotor on the short route with the pid_lookahead plugin
# (the test switches the controller with --set where needed).
name: sim_test_run
vehicle: vehicle.yaml
route: route.yaml
controller: {type: pid_lookahead, params: {}}
aero: {type: rpm, params: {}}
initial: {position_m: [0, 0, 0], velocity_m_s: [0, 0, 0], attitude_rpy_rad: [0, 0, 0], omega_body_rad_s: [0, 0, 0], rotors_at_hover: true}
constraint: {type: none}
time: {dt_s: 0.001, control_dt_s: 0.0, record_dt_s: 0.002, t_end_s: 40}
stop: {on_route_complete: true, settle_time_s: 1.0}
metrics: []
output: {timeseries: true, report: false, plots: false}
