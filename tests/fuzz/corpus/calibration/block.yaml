# calibrate's output
camera_from_lidar:
  matrix: [0.9990482216, -0.0436193874, 0, 0, 0.0436193874, 0.9990482216, 0, 0, 0, 0, 1, 0.1, 0, 0, 0, 1]
intrinsics:
  u0: 24
  v0: 32
  c: 1
  d: 0
  e: 0
  a: [30, -12]
image:
  rows: 48
  cols: 64
  ring_min_px: 8
  ring_max_px: 23
rounds: [{cost: 1.5}]
