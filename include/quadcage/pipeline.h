// quadcage's public entry point: the whole remesher in one call (docs/api.md).
//
//   #include <quadcage/pipeline.h>
//   qc::RemeshResult r = qc::remesh(const qc::TriMesh& M, const qc::RemeshOptions& o, qc::Progress* p);
//
// Installed as include/quadcage/pipeline.h; the stage headers are under include/quadcage/remesh,
// subdiv and export (one header per stage), all reachable through quadcage::remesh et al.
#pragma once

#include "remesh/pipeline.h"
