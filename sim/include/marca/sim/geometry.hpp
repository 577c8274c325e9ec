// The simulator uses the chair's own ODE-free map loaders (agents/maps,
// marca::maps); this header keeps their names reachable as marca::sim::*.
#pragma once

#include "marca/maps/geometry.hpp"

namespace marca::sim {
using namespace marca::maps;  // NOLINT(google-build-using-namespace): one set of loaders, two names
}  // namespace marca::sim
