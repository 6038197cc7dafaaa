scans:
  - {file: ref.ply, format: ply}
initial_guess:
  tls_from_map: {matrix: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
control_points:
  - {map: [0, 0, 0], tls: [0.1, 0, 0]}
