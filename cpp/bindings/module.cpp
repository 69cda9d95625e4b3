// The compiled core as the Python module rotornav._core: one binding file per topic.
#include "common.hpp"

NB_MODULE(_core, m) {
  m.doc() = "rotornav's compiled core: ray casting, the hit-count grid, grid searches, the helicopter.";
  using namespace rotornav::bindings;
  bind_raycast(m);
  bind_grid(m);
  bind_match(m);
  bind_field(m);
  bind_astar(m);
  bind_heli(m);
}
