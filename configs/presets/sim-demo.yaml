# simulate --preset demo: a corridor with 3 rooms each side, a ≥ 100 m run with turns through
# rooms and corridor, 3 stations in the ROI, full-size ring images.
simulate:
  scene:
    rooms_per_side: 3
  robot:
    path_length_m: 100
  camera:
    period_s: 10
  gimbal:
    # A survey gimbal's absolute encoders (~0.02 deg after calibration), not the hobby-servo
    # 0.3 deg default: the station heading is seen through the yaw readings only
    # (docs/fine.md, Observability), so the encoder class bounds it. tiny keeps 0.3 deg.
    encoder_sigma_deg: 0.02
  station:
    count: 3
    state_s: 2.0
  tls:
    step_deg: 0.2
  georeference:
    # The deliverables carry a CRS (WGS 84 / UTM 50N) and the report and 3D view show it.
    enabled: true
