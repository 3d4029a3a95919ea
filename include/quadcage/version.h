// quadcage public umbrella headers live in include/quadcage/; stage headers are installed as
// <quadcage/remesh/...>, <quadcage/subdiv/...>, <quadcage/export/...> (include path include/quadcage
// is also exported, so "remesh/x.h" resolves as inside the source tree).
#pragma once
#define QUADCAGE_VERSION_MAJOR 0
#define QUADCAGE_VERSION_MINOR 1
#define QUADCAGE_VERSION_PATCH 0
