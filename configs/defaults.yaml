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

coarse:
  # lio: tightly coupled LiDAR-inertial IESKF (FAST-LIO2 style); lidar_only: the same code
  # without IMU (constant-velocity prediction, KISS-ICP style baseline); external: no odometry,
  # the map is built with external_trajectory [lio|lidar_only|external].
  mode: lio
  # TUM file (map_from_base) used by mode external, relative to the working directory [path].
  external_trajectory: ""
  # Static window at the start of the IMU for gravity and gyro bias [s].
  init_duration_s: 1.0
  # Fewest IMU samples in the static window; fewer is an error naming imu.csv [samples].
  init_min_samples: 50
  # Largest per-axis gyro spread in the static window; more means the robot moved [rad/s].
  init_max_gyro_std_radps: 0.1
  # Largest per-axis accelerometer spread in the static window [m/s^2].
  init_max_acc_std_mps2: 0.6
  # Gyro white noise of one sample (density × sqrt(rate)) [rad/s].
  gyro_noise_radps: 0.03
  # Accelerometer white noise of one sample [m/s^2].
  acc_noise_mps2: 0.2
  # Gyro bias random walk [rad/s/sqrt(s)].
  gyro_bias_walk: 1.0e-4
  # Accelerometer bias random walk [m/s^2/sqrt(s)].
  acc_bias_walk: 1.0e-3
  # Prior sigma of the gyro bias after the static initialization [rad/s].
  init_gyro_bias_sigma: 0.005
  # Prior sigma of the accelerometer bias [m/s^2].
  init_acc_bias_sigma: 0.05
  # Prior sigma of each gravity component (map frame) [m/s^2].
  init_gravity_sigma: 0.01
  # Points nearer to the LiDAR are dropped (robot body) [m].
  min_range_m: 0.5
  # Points farther from the LiDAR are dropped [m].
  max_range_m: 60
  # Voxel size of the per-frame downsampling before the update [m].
  scan_voxel_m: 0.5
  # Voxel edge of the odometry's hash map [m].
  map_voxel_m: 1.0
  # Points kept per map voxel at most [points].
  map_max_points_per_voxel: 20
  # A map point closer than this to one already in its voxel is not added [m]. Wide enough
  # that a voxel is not filled by the first scan lines crossing it (their points are nearly
  # collinear and give ill-conditioned planes); later frames' lines fill it up.
  map_min_spacing_m: 0.2
  # Map voxels farther than this from the sensor are dropped (bounded memory) [m].
  map_max_distance_m: 80
  # Neighbours of the point-to-plane fit [points].
  knn: 5
  # Farthest neighbour of a plane fit [m].
  max_neighbor_dist_m: 0.5
  # A neighbour farther than this from the fitted plane rejects the plane [m].
  plane_max_residual_m: 0.05
  # Largest ratio of the smallest to the middle variance of the neighbours of a plane; larger
  # means the neighbours straddle an edge between two surfaces [-].
  plane_max_flatness: 0.01
  # Sigma of one point-to-plane residual in the update [m].
  lidar_sigma_m: 0.03
  # Residuals larger than this are not used [m].
  outlier_residual_m: 0.1
  # Iterations of the iterated Kalman update at most [-].
  max_iterations: 5
  # The first iterations search neighbours and fit planes again; later ones do so only while
  # the step is above 10× the convergence thresholds, else they keep the planes [-].
  research_iterations: 2
  # Iterating stops when the rotation step is below this [rad] ...
  converge_rot_rad: 1.0e-4
  # ... and the translation step is below this [m].
  converge_trans_m: 1.0e-3
  # A frame with fewer matched points is not updated (keeps the prediction) [points].
  min_matched_points: 30
  # lidar_only: prior sigma of the constant-velocity rotation prediction [rad].
  cv_sigma_rot_rad: 0.1
  # lidar_only: prior sigma of the constant-velocity position prediction [m].
  cv_sigma_pos_m: 0.5
  # Voxel size of the written coarse map W/coarse/map.ply [m].
  output_voxel_m: 0.05
  # Cell size of the top-view picture W/coarse/topview.svg [m].
  svg_cell_m: 0.1
  # Travelled distance of the relative pose error in the metrics [m].
  rpe_distance_m: 10

fine:
  # GICP (stages/common/gicp.h, plane-to-plane): Gauss-Newton iterations per alignment [count].
  gicp_max_iterations: 100
  # Neighbours (self included) of each point's covariance [count].
  gicp_num_neighbors: 12
  # Plane regularization: smallest covariance eigenvalue relative to the other two [unitless].
  gicp_covariance_epsilon: 0.001
  # GICP converged when the step's rotation is below this [rad] ...
  gicp_rotation_epsilon_rad: 1.0e-5
  # ... and its translation below this [m].
  gicp_translation_epsilon_m: 1.0e-5
  # Levenberg damping added to the GICP Hessian's diagonal [unitless].
  gicp_damping: 1.0e-6
  # IRLS kernel of the GICP pairs [none|huber|cauchy].
  gicp_robust_kernel: huber
  # Scale of that kernel on the pair residual [m].
  gicp_robust_kernel_width_m: 0.05
  # Fewer pairs than this: the alignment did not converge [count].
  gicp_min_inliers: 200
  # OpenMP threads of GICP and of the Ceres solve [count].
  num_threads: 2
  # Voxel edge of the clouds that are registered (the output map keeps every point) [m].
  voxel_m: 0.04
  # Shrinking correspondence distances of the pre-registration (chain of gimbal states and
  # station cloud to coarse map): the first must exceed the prior's error at the walls [m].
  map_correspondence_m: [1.0, 0.5, 0.25]
  # Correspondence distance of the pose-graph edges (scan pairs, scan to coarse map) [m].
  pair_correspondence_m: 0.1
  # Coarse-map points farther than this from a station are not used [m].
  map_crop_radius_m: 15
  # Scans of two stations whose origins are farther apart than this get no edge [m].
  max_pair_distance_m: 12
  # An edge with fewer inliers than this share of its source points is rejected [0..1].
  min_inlier_fraction: 0.3
  # Stiffness of the gimbal's fixed transforms (session.yaml), rotation [deg] ...
  mount_sigma_deg: 0.01
  # ... and translation [m].
  mount_sigma_m: 0.0005
  # Prior that the standing base is level (roll and pitch, from the IMU's gravity) [deg].
  level_sigma_deg: 0.01
  # Weight of a scan-to-coarse-map edge relative to a scan pair: the coarse map carries the
  # odometry's drift and a thicker surface, so it anchors the fine region without bending it
  # [unitless].
  map_information_scale: 0.05
  # An edge whose residual after the solve exceeds this rotation is an outlier [deg] ...
  outlier_rotation_deg: 0.1
  # ... or this translation [m].
  outlier_translation_m: 0.01
  # Outlier edges rejected per round, one per re-solve [count].
  max_rejections_per_round: 10
  # Re-linearizations: GICP edges again from the solved poses, then a new solve [count].
  refine_rounds: 2
  # Ceres iterations per graph solve [count].
  max_solver_iterations: 100
  # Height (map z) of the horizontal slice drawn in before.svg / after.svg [m].
  slice_z_m: 1.5
  # Thickness of that slice [m].
  slice_thickness_m: 0.05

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
