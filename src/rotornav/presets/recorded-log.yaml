# Recorded SICK-class laser logs, such as the shared CARMEN ones: rotornav slam's default.
# Recorded SICK-class logs (1 deg beams, about 1 cm noise, key-framed with up to 1.5 m and
# 90 deg between scans), as the shared CARMEN logs are: `rotornav slam` uses it by default.
# Use: rotornav slam LOG --preset recorded-log (a --config file is laid over it).
grid:
  # 2 cm cells. No free-space evidence: with it mit-csail matched 53 % instead of 100 % (its
  # 1 deg beams, 2 cm cells and scans up to a metre apart leave few crossings to weigh).
  cell_m: 0.02
  free_ratio: 0.0
  # Three joining hits between consecutive returns of one surface: 1 deg beams leave far walls
  # as dots. With the map restarts: intel 98.5 -> 98.7 % matched, aces 97.3 -> 99.1 % (RPE 4.2
  # -> 3.6 cm), mit-csail ATE 0.29 -> 0.12 m.
  join_points: 3
  # No surface evidence (and no heading refinement on it, below): one-degree beams leave a
  # neighbourhood a few returns metres apart. With it (its noise set to 1 cm), aces matched
  # 96.8 % instead of 98.6 % (RPE 3.24 -> 3.66 cm) and mit-csail's ATE went from 0.13 to 9.5 m.
  surface_block_m: 0.0
  # No sided hits: from a few returns a degree apart a neighbourhood's normal is poor; with
  # them aces's RPE went from 3.24 to 3.53 cm and each step turned 0.3 cm sideways.
  sided_hits: false
  # A SICK's noise, about 1 cm at every range (with the map's own 2 cm, below: errors scored
  # in 3 cm; at 2 or 4 cm aces's RPE was 3.37 and 3.56 cm against 3.24).
  range_noise_m: 0.01
  range_noise_rel: 0.0
slam:
  max_error: 1.5
  min_inliers: 30
  key_distance_m: 0.0
  key_angle_deg: 0.0
  # A scan that does not match starts a new map: from a lost pose every later match against
  # the old map went wrong too (intel: 55 % matched and 14.5 cm RPE without; 98.5 % and 2.6 cm
  # with a restart after one unmatched scan).
  restart_after: 1
  # No re-anchoring at the first pose: it is GMapping's, not a known truth (with it mit-csail's
  # ATE 0.12 -> 0.22 m, intel 6.1 -> 9.5 m, aces 24.7 -> 27.1 m).
  anchor_scans: 0
  matcher:
    surface_heading_steps: 0
    map_sigma_m: 0.02
    min_points: 20
    virtual_window_m: 0.1
    virtual_window_rel: 0.0
    # No mean shift: with three steps aces matched 98.2 % (4 new maps) instead of 99.1 % and
    # mit-csail's ATE went from 0.12 to 0.21 m (intel gained: 98.7 -> 99.1 %).
    virtual_recentre: 0
    # Key-framed scans move far: with one re-cast mit-csail matched 84 % instead of 100 %.
    recasts: 2
    # A wide coarse start: scans up to 1.5 m and 90 deg apart.
    coarse_xy_m: 1.5
    coarse_psi_deg: 100.0
    coarse_res_m: 0.05
    coarse_res_psi_deg: 0.25        # about a field cell at 15 m: far points pin the heading
    coarse_max_range_m: 80.0        # the far end of a corridor fixes the position along it
    coarse_candidates: 3
    coarse_prior_xy: 0.05
    coarse_prior_psi: 2.0e-05
    coarse_refresh_hits: 1
    refine_radius_xy_m: 0.1
    refine_radius_psi_deg: 1.5
