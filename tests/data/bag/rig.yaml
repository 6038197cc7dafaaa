# The rig of the bag import tests (tests/support/make_bags.py writes 48 x 64 images): the rig:
# section of session.yaml, plus the co-calibration capture. session_id and recorded_at come
# from the bag.
site: Test room (bags)
rig:
  lidar:
    model: livox-mid360
    fov_deg: {horizontal: 360, vertical_min: -7, vertical_max: 52}
    range_m: {min: 0.1, max: 40}
  camera:
    model: ring-omni
    image: {rows: 48, cols: 64, ring_min_px: 8, ring_max_px: 23}
    intrinsics: {u0: 24, v0: 32, c: 1, d: 0, e: 0, a: [30, -12, 0, 0, 0]}
  camera_from_lidar: {rx: 0, ry: 0, rz: 0, tx: 0, ty: 0, tz: 0.1}
  gimbal:
    base_from_yaw: {matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
    yaw_from_pitch: {matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
    pitch_from_lidar: {matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
    encoder_sigma_deg: 0.3
  imu:
    acc_unit: g
    lidar_from_imu: {matrix: [1, 0, 0, 0.011, 0, 1, 0, 0.02329, 0, 0, 1, -0.04412, 0, 0, 0, 1]}
calibration: {station: S01, state: 0}
