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
  # Eigenvalues of the unweighted point-to-plane information matrix sum(h h^T) (6x6 over
  # rotation and translation) below this mark degenerate directions (e.g. along a corridor);
  # the LiDAR's information there is dropped and the prediction carries them [-].
  degenerate_min_eigenvalue: 10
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

plan:
  # Occupancy voxel edge [m]. Free space is carved along the mobile run's rays.
  voxel_m: 0.1
  # Coarse-map points that make a voxel occupied [points]; 2 ignores isolated stray returns
  # (mixed returns at depth edges).
  min_hits: 2
  # Rays carve free space up to this distance before their point [m] (range noise, the
  # sensor's motion during a frame).
  carve_stop_m: 0.15
  # Obstacles lower than this above the floor are ignored (thresholds, cables) [m].
  step_height_m: 0.1
  # The robot with its mast needs free space up to this height above the floor [m].
  mast_height_m: 1.0
  # Radius of the robot's footprint disc [m]; a viewpoint keeps this clear of obstacles.
  footprint_radius_m: 0.5
  # ROI polygon x0, y0, x1, y1, ... in the map frame [m]; [] = the roi of session.yaml.
  roi_polygon: []
  # ROI height range [z_min, z_max] [m]; [] = the roi of session.yaml.
  roi_z: []
  # ROI surface sampling cell [m]: one sample per cell that holds coarse-map points.
  sample_spacing_m: 0.2
  # Coarse-map points a sampling cell needs to become a sample [points].
  sample_min_points: 3
  # Radius of the neighbourhood whose PCA gives a sample's normal [m].
  normal_radius_m: 0.25
  # Nearest usable range of the scanner [m] (Mid-360: 0.1 m blind zone, plus the robot).
  range_min_m: 0.5
  # Farthest usable range [m] (well inside 40 m at 10 % reflectivity).
  range_max_m: 15
  # Half angle of the unseen cone about straight down [deg]: 360 x 300 deg FoV -> 30.
  blind_cone_half_angle_deg: 30
  # Largest incidence angle (ray vs surface normal) that counts as covered [deg].
  max_incidence_deg: 70
  # Angular spacing of a stationary scan's points [deg] (2 s per gimbal state fills 0.1 deg).
  angular_step_deg: 0.1
  # Required point spacing on the surface [m]: range * step / cos(incidence) must not exceed it.
  max_point_spacing_m: 0.03
  # Occupied voxels within margin / cos(incidence) of a sample do not occlude it [m].
  occlusion_margin_m: 0.15
  # Spacing of the candidate viewpoint lattice on the reachable floor [m].
  candidate_spacing_m: 0.5
  # Candidates lie within this distance of the ROI polygon [m].
  candidate_margin_m: 2.0
  # Stop adding viewpoints once this share of the ROI samples is covered [0..1].
  target_coverage: 0.97
  # Stop when the best viewpoint would add less than this share of the samples [0..1].
  min_gain_share: 0.002
  # Each new viewpoint shares at least this share (of the smaller scan's samples) with a
  # chosen one, so that the scans can be registered [0..1].
  min_overlap: 0.3
  # Hard limit on the number of viewpoints [-].
  max_viewpoints: 30
  # Local improvement moves (drop a redundant viewpoint, swap one for a better candidate) [-].
  improvement_rounds: 50
  # Coarsest uniform grid tried for the baseline, in candidate lattice cells [cells].
  max_grid_step: 12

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
