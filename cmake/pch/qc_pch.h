// Precompiled header of the quadcage libraries and tools (build time only; never installed).
// The heavy third-party headers almost every translation unit includes: OpenMesh (through
// core/mesh_types.h), Eigen's core, nlohmann::json and the common standard headers. A cold
// build on 2 cores spent most of its time re-parsing these (see README, "Build time").
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/mesh_types.h"
