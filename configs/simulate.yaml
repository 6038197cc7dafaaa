# hybridmap simulate: every key of the session simulator, with its unit. These are the
# defaults; a preset (configs/presets/sim-<name>.yaml) overrides some of them, then --config
# files and --set sub.key=value (e.g. --set lidar.angle_sigma_deg=0.05). sim/README.md
# explains each model.
simulate:
  session:
    clock_start_s: 1797062400      # session clock at the run's start, Unix time [s]
    recorded_at: "2026-12-12T08:00:00Z"  # ISO 8601 UTC of clock_start_s (session.yaml)
  scene:
    rooms_per_side: 0              # rooms each side of the corridor; 0 = one room only [-]
    room_width_m: 6                # room size along the corridor (x) [m]
    room_depth_m: 8                # room size across the corridor (y) [m]
    corridor_width_m: 2.4          # [m]
    height_m: 3                    # floor to ceiling [m]
    wall_thickness_m: 0.15         # [m]
    door_width_m: 1.0              # [m]
    door_height_m: 2.1             # [m]
    furniture: true                # cabinet, table, column, ramp, sofa, posters, stickers
    posters: 2                     # colour-block posters per room, 0-2 (texture the LiDAR
                                   # does not see; fewer = a plainer scene) [-]
  robot:
    speed_m_s: 0.8                 # cruise speed [m/s]
    accel_m_s2: 0.5                # longitudinal acceleration limit [m/s²]
    lateral_accel_m_s2: 0.6        # lateral acceleration limit in turns [m/s²]
    path_length_m: 22              # the run continues until its control polygon is this long [m]
    loop_inset_m: 1.3              # in-room loop distance from the walls [m]
    spacing_m: 1.0                 # control-polygon subdivision (corner tightness) [m]
    hold_s: 2.0                    # static time at the start and the end of the run [s]
  lidar:
    points_per_s: 200000           # pulse rate (Mid-360: 200 000) [1/s]
    frame_rate_hz: 10              # mobile-run frame rate [Hz]
    channels: 4                    # lasers sweeping in parallel [-]
    revolutions_hz: 10             # azimuth turns per second of the pattern [Hz]
    sweeps_per_rev: 17.618034      # elevation sweeps per turn; irrational = non-repetitive [-]
    fov_min_deg: -7                # lowest elevation [deg]
    fov_max_deg: 52                # highest elevation [deg]
    range_min_m: 0.1               # blind zone [m]
    range_max_10_m: 40             # detection range at 10 % reflectivity [m]
    range_max_80_m: 70             # detection range at 80 % reflectivity [m]
    range_sigma_0_m: 0.01          # range noise 1σ at 0 m [m]
    range_sigma_per_m: 0.001       # range noise 1σ growth per metre (2 cm at 10 m) [m/m]
    angle_sigma_deg: 0.1           # beam direction noise 1σ per axis [deg]
    divergence_deg: 0.25           # beam footprint probed for mixed returns [deg]
    mixed_gap_m: 0.1               # depth step above which a footprint may mix [m]
    mixed_prob: 0.5                # probability that such a footprint mixes [0-1]
    intensity_sigma: 2.0           # reflectivity noise 1σ [0-255 units]
  imu:
    rate_hz: 200                   # [Hz]
    gyro_noise: 0.0017             # gyro white-noise density [rad/s/√Hz]
    acc_noise: 0.012               # accelerometer white-noise density [m/s²/√Hz]
    gyro_bias_rw: 2.0e-5           # gyro bias random walk [rad/s²/√Hz]
    acc_bias_rw: 3.0e-4            # accelerometer bias random walk [m/s³/√Hz]
    gyro_bias0: 0.002              # initial gyro bias 1σ per axis [rad/s]
    acc_bias0: 0.03                # initial accelerometer bias 1σ per axis [m/s²]
    lidar_from_imu_t_m: [0.011, 0.02329, -0.04412]  # IMU origin in the lidar frame [m]
  camera:
    rows: 2048                     # image rows (u) [px]
    cols: 2448                     # image columns (v) [px]
    a_px: [-230, 520, 10]          # r(θ) = a0 + a1 θ + a2 θ² at 2048 rows, scaled by rows/2048
                                   # [px, px/rad, px/rad²]
    theta_min_deg: 58              # inner edge of the ring, from the optical axis [deg]
    theta_max_deg: 122             # outer edge of the ring [deg]
    from_lidar_rxyz_deg: [0, 0, 90]  # camera_from_lidar design rotation, R = Rz·Ry·Rx [deg]
    from_lidar_t_m: [0, 0, -0.10]  # camera_from_lidar design translation [m]
    exposure_us: 4000              # exposure of the middle bracket [µs]
    saturation_us: 8000            # exposure that saturates white in full light [µs]
    bracket: [0.25, 1, 4]          # exposure factors of a bracket, 3 to 5 of them [-]
    period_s: 3                    # image interval during the mobile run [s]
    ambient: 0.15                  # ambient share of the lighting [0-1]
    light_falloff_m: 3             # distance at which a ceiling light's power halves [m]
    light_power: 4                 # a ceiling light's irradiance at 0 m over the ambient's [-]
    vignetting: 0.35               # brightness loss at the ring's edges [0-1]
    read_noise_dn: 1.5             # read noise 1σ [DN, linear 8-bit]
    shot_noise: 0.3                # shot-noise variance per DN of signal [DN]
    gamma: 2.2                     # encoding gamma of the 8-bit output [-]
    mono: false                    # monochrome camera: 8-bit grey PNG brackets, the Rec. 709
                                   # luminance of the radiance, noise once per pixel [true|false]
  gimbal:
    base_from_yaw_t_m: [0, 0, 0.55]     # yaw axis origin in the base frame [m]
    yaw_from_pitch_t_m: [0, 0, 0.12]    # pitch axis origin in the yaw frame [m]
    pitch_from_lidar_t_m: [0.03, 0, 0.05]  # lidar origin in the pitch frame [m]
    encoder_sigma_deg: 0.3              # true angle − encoder reading, 1σ [deg]
  station:
    count: 2                       # auto-placed stations (ignored with --stations) [-]
    pitch_deg: [0, 45, 90, 135, 180]  # commanded pitch per gimbal state [deg]
    yaw_deg: [0, 0, 0, 0, 0]       # commanded yaw per gimbal state [deg]
    state_s: 1.0                   # integration time per state (T) [s]
    settle_s: 1.0                  # gimbal move and settle time between states [s]
    transit_s: 20                  # unrecorded drive between stations [s]
    calibration_state: 0           # gimbal state of the calibration capture [-]
    guess_sigma_m: 0.05            # station.yaml (approximate pose) error 1σ per axis in x, y [m]
    guess_sigma_deg: 1.0           # station.yaml heading error 1σ [deg]
  tls:
    count: 1                       # tripod scans (0 = none) [-]
    step_deg: 0.5                  # angular step in azimuth and elevation [deg]
    elevation_min_deg: -60         # lowest elevation (tripod shadow below) [deg]
    elevation_max_deg: 90          # highest elevation [deg]
    range_sigma_m: 0.0015          # range noise 1σ [m]
    angle_sigma_deg: 0.002         # direction noise 1σ [deg]
    height_m: 1.5                  # scanner centre above the floor [m]
    offset_m: 30                   # tls_from_map translation up to this far [m]
    initial_guess: true            # write a rough tls_from_map into tls/tls.yaml
    guess_rot_deg: 2               # rotation error of that guess [deg]
    guess_trans_m: 0.5             # translation error of that guess [m]
    format: e57                    # tls.yaml lists e57 (reference.e57, a data3D per setup) | ptx
    e57_resolution_m: 0.0001       # E57 coordinate step [m]
  perturb:
    rot_deg: 1.5                   # camera_from_lidar truth − guess per axis, |·| in [½, 1]× [deg]
    trans_m: 0.03                  # same for the translation [m]
    centre_px: 5                   # same for u0 and v0 [px of the simulated image]
    affine: 0.002                  # c − 1, d and e of the truth: uniform in ± this [-]
  georeference:                    # session.yaml `georeference` (docs/session-format.md)
    enabled: false                 # write it; the demo preset turns it on [-]
    lat_deg: 22.3364               # map origin: HKUST, Clear Water Bay, Hong Kong, WGS 84 [deg]
    lon_deg: 114.2635              # [deg]
    h_m: 25.0                      # map origin ellipsoidal height, WGS 84 [m]
    heading_deg: 30.0              # azimuth of the map x axis, clockwise from north [deg]
    crs: "EPSG:32650"              # WGS 84 / UTM zone 50N, the origin's zone (checked) [-]
