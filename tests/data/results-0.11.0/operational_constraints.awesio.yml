metadata:
  name: ap2 operational constraints
  description: Ampyx AP2, model form and envelope of the reference paper (PC2017)
  note: 'The flight envelope every cycle of the power curve kept (awesopt''s configuration,
    SI units: m, m/s, N, s) and the curve''s cut-in, rated and cut-out wind speeds
    at the reference height 10 m.'
  awesIO_version: 0.1.0
  schema: operational_constraints_schema.yml
  system_type: pumping_ground_gen
wind_envelope:
  cut_in_wind_speed: 9.5
  rated_wind_speed: 10.0
  cut_out_wind_speed: 10.5
flight_envelope:
  altitude:
    min: 100.0
    max: 1000.0
tether_constraints:
  max_tether_force: 5000.0
  min_tether_force: 50.0
  tether_length:
    min: 1.0
    max: 700.0
  max_tether_speed: 9.5
cycle_constraints:
  reel_out_speed:
    max: 9.5
  reel_in_speed:
    max: 9.5
  min_cycle_time: 5.0
  max_cycle_time: 64.0
safety_constraints:
  min_ground_clearance: 100.0
airspace_constraints:
  max_altitude_agl: 1000.0
