# simulate --preset full: the whole ~40 × 30 m floor (5 rooms each side of a 40 m corridor).
simulate:
  scene:
    rooms_per_side: 5
    room_width_m: 7.85
    room_depth_m: 13.65
  robot:
    path_length_m: 400
  camera:
    period_s: 10
  station:
    count: 5
    state_s: 2.0
  tls:
    count: 2
    step_deg: 0.2
