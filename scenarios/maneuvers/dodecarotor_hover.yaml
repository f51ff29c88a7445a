# Dodecarotor: hover at 10 m on the control model (paper §5.1 reference case). The controller holds
# its initial point (no route); the run ends at t_end.
name: dodecarotor_hover
vehicle: ../../vehicles/dodecarotor/vehicle.yaml
controller: {type: pid_lookahead, params: {}}
aero: {type: rpm, params: {}}
initial: {position_m: [0, 0, 10], velocity_m_s: [0, 0, 0], attitude_rpy_rad: [0, 0, 0], omega_body_rad_s: [0, 0, 0], rotors_at_hover: true}
constraint: {type: none}
time: {dt_s: 0.002, control_dt_s: 0.0, record_dt_s: 0.002, t_end_s: 10}
stop: {on_route_complete: false, settle_time_s: 0.0}
metrics: [{type: efficiency}, {type: smoothness}]
output: {timeseries: true, report: true, plots: true}
