# The Hokuyo UTM-30LX's datasheet noise instead of the paper's 1.5 %: 30 mm (one sigma)
# up to 10 m, 50 mm up to 30 m. The SLAM is told the same noise.
# Use: rotornav fly --config utm30lx (or any command's --config).
laser:
  range_noise: 0.0
  range_noise_steps_m: [[10.0, 0.03], [30.0, 0.05]]
slam:
  matcher:
    sigma_m: 0.03
    sigma_rel: 0.0
grid:
  surface_noise_m: 0.03
  surface_noise_rel: 0.0
