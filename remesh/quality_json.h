// JSON of a quality report (core/metrics.h): the object of `quadcage stats --json` and of the
// remesh report's "quality". Keys as docs/metrics.md lists them (reference keys only when the
// report has a reference), NaN values as null.
#pragma once

#include "core/metrics.h"

#include <nlohmann/json.hpp>

namespace qc {

nlohmann::json to_json(const QualityReport& report);

}  // namespace qc
