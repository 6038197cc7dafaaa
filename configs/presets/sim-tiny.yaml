# simulate --preset tiny: one 6 × 8 m room, a ≥ 20 m run, 2 stations, small images. For tests.
simulate:
  robot:
    speed_m_s: 1.0
    lateral_accel_m_s2: 0.8
  camera:
    rows: 256
    cols: 306
