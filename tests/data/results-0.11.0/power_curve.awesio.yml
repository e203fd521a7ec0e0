metadata:
  name: ap2 power curve
  description: Ampyx AP2, model form and envelope of the reference paper (PC2017)
  note: Average electrical power of power-optimal periodic pumping cycles (6-DOF optimal
    control, awesopt); verified points only. Wind speeds at the reference height 10
    m, log profile.
  awesIO_version: 0.1.0
  schema: power_curves_schema.yml
  time_created: '2026-12-24T02:11:03+00:00'
  model_config:
    wing_area_m2: 3.0
    nominal_power_w: 10202.089992263482
    nominal_tether_force_n: 2853.527677862711
    cut_in_wind_speed_m_s: 9.5
    cut_out_wind_speed_m_s: 10.5
    operating_altitude_m: 159.34528960893255
    tether_length_operational_m: 699.9995722913436
  wind_resource:
    n_clusters: 1
    reference_height_m: 10.0
    data_source: log wind profile of awesopt (roughness 0.1 m)
altitudes_m:
- 10.0
- 25.0
- 50.0
- 100.0
- 150.0
- 200.0
- 300.0
- 400.0
- 500.0
reference_wind_speeds_m_s:
- 9.5
- 10.0
- 10.5
power_curves:
- profile_id: 1
  speed_ratio_at_operating_altitude: 1.6011696149306547
  u_normalized:
  - 1.0
  - 1.1989700043360185
  - 1.3494850021680092
  - 1.4999999999999998
  - 1.5880456295278405
  - 1.6505149978319904
  - 1.7385606273598309
  - 1.801029995663981
  - 1.8494850021680094
  v_normalized:
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  probability_weight: 1.0
  cycle_power_w:
  - 9916.48749119987
  - 10150.184012215544
  - 10202.089992263482
  reel_out_power_w:
  - 19797.659878163686
  - 20245.364907663847
  - 20859.62630706436
  reel_in_power_w:
  - -489.7132797565347
  - -481.3964423217935
  - -455.44632253740616
  reel_out_time_s:
  - 32.82813602929668
  - 32.82814294419959
  - 31.999998148456523
  reel_in_time_s:
  - 31.171844401995454
  - 31.171850968017885
  - 31.999998148456527
  cycle_time_s:
  - 63.999980431292144
  - 63.999993912217484
  - 63.999996296913054
