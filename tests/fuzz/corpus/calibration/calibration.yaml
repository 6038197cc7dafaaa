camera_from_lidar: {matrix: [1, 0, 0, 0.01, 0, 1, 0, -0.02, 0, 0, 1, 0.1, 0, 0, 0, 1]}
intrinsics: {u0: 240, v0: 320, c: 1, d: 0.001, e: -0.001, a: [300, -120, 2.5, 0.1, 0]}
image: {rows: 480, cols: 640, ring_min_px: 80, ring_max_px: 230}
