# The paper's own system (Potyagaylo, Rand and Kanza, 2012), for comparison.
# What rotornav added is left out: the SLAM grid holds hit counts alone; Algorithm 1 matches
# from the guess (no coarse start, no re-cast, a virtual ray ends at the first hit cell); a
# match sets the pose (no prior, no gate, no filter); A* on 0.5 m cells; SLAM once a second;
# the one-step linear inverse simulation. Not for flying: in the default office (`rotornav fly
# --preset paper`) the rotor touches a door frame after 11 s and 2 m (SLAM error 4.8 cm RMS;
# with rotornav's controller the same at 11.6 s; with A* on 0.1 m cells as well, the pose is
# lost at 6 s). What each addition is worth: docs/slam_notes.md, mission_notes.md,
# settings_notes.md.
grid:
  free_ratio: 0.0
  sided_hits: false
  join_points: 0
  surface_block_m: 0.0
slam:
  anchor_scans: 0
  matcher:
    virtual_window_m: 0.0
    virtual_window_rel: 0.0
    virtual_recentre: 0
    recasts: 0
    coarse_xy_m: 0.0
    coarse_psi_deg: 0.0
    coarse_retry_error: 0.0
    profile_half_m: 0.0
    surface_heading_steps: 0
planner:
  astar_cell_m: 0.5
  astar_free_space: false
control:
  horizon_steps: 1
  model: linear
  bias_gain: 0.0
mission:
  slam_rate_hz: 1.0
  preflight_scans: 0
  innovation_gate_m: 0.0
  position_filter: alpha-beta
  prediction_std_m: 0.0
