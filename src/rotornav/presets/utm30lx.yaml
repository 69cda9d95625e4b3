# The Hokuyo UTM-30LX datasheet's range noise, the SLAM told the same.
# In place of the paper's 1.5 % of the range: 30 mm (one sigma) up to 10 m, 50 mm up to 30 m.
# The SLAM believes 30 mm at every range (its matcher adds the map's own error to it).
# Use: rotornav fly --preset utm30lx (or any command's --preset).
laser:
  range_noise: 0.0
  range_noise_steps_m: [[10.0, 0.03], [30.0, 0.05]]
grid:
  range_noise_m: 0.03
  range_noise_rel: 0.0
slam:
  matcher:
    # The map's own error is small beside 30 mm (added to it, not in quadrature): the default
    # office, noise seeds 0 to 3, SLAM RMS 0.57, 1.11, 1.75, 1.75 cm with 0.1 mm here; 2.75,
    # 3.03, 1.62, 3.56 cm with the default 1 cm.
    map_sigma_m: 0.0001
