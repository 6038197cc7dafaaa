# hybridmap defaults: one section per stage; every key of every stage lives here and only here
# (the binary embeds this file at build time). Override with `--config FILE` (same layout, any
# subset of sections and keys) or `--set key=value` / `--set stage.key=value`. Unknown sections
# and keys are errors. Units are given in brackets.

ingest:
  # Largest allowed gap between consecutive IMU samples [s]. The Mid-360 IMU runs at 200 Hz.
  max_imu_gap_s: 0.05
  # Lowest acceptable median IMU rate [Hz].
  min_imu_rate_hz: 100
  # Allowed relative deviation of the median |acc| from 1 g [-]; catches a wrong acc_unit.
  acc_unit_tolerance: 0.15
  # Largest allowed gap between consecutive LiDAR frames [s] (10 Hz nominal).
  max_frame_gap_s: 0.5
  # Largest per-point time t within a mobile-run frame [s] (frames span 0.1 s).
  max_point_time_s: 0.15
  # Tolerance on per-point t below 0 and above a scan's span [s].
  point_time_slack_s: 0.005
  # A frame or stationary scan with fewer points is reported [points].
  min_points_per_cloud: 100
  # At most this many problems are listed per file [-].
  max_problems_per_file: 20
  # Read every image header to check size and bit depth [true|false].
  check_images: true

report:
  # Calibration passes when the projection error (paper eq. 10) is at most this [px].
  max_projection_error_px: 3.0
  # Coarse passes when the trajectory ATE vs truth (simulated sessions) is at most this [m].
  max_ate_m: 0.05
  # Fine map passes when the median plane thickness 4*sqrt(lambda3) is at most this [mm].
  max_fine_precision_mm: 20
  # Fine map passes when the mean |distance| to the registered TLS scan is at most this [mm].
  max_accuracy_mm: 3
  # Export passes when at least this share of the points has a colour [0..1].
  min_colour_coverage: 0.9
