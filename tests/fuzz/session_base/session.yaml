format_version: 1
session_id: fuzz-1
site: Fuzz room
recorded_at: 2026-12-12T08:00:00Z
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
    lidar_from_imu: {matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
georeference:
  origin: {lat: 22.3, lon: 114.2, h: 10}
  heading_deg: 15
  crs: EPSG:32650
roi:
  polygon: [[-2, -2.5], [2, -2.5], [2, 2.5], [-2, 2.5]]
  z_min: -0.5
  z_max: 2.5
calibration:
  station: S01
  state: 0
