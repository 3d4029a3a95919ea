// JSON of the fit's results, the one mapping the CLI (`stats --limit`, `fit --report`), the
// pipeline's report (`limit_fit`) and the Python module (`quadcage.fit`, `limit_deviation`) share.
// Keys are the structs' field names (seconds_total as "seconds"); lengths in % of the diagonal as
// the fields say.
#pragma once

#include "fit/limit_deviation.h"
#include "fit/limit_fit.h"

#include <nlohmann/json.hpp>

namespace qc {

nlohmann::json to_json(const LimitDeviation& d);
nlohmann::json to_json(const LimitFitStats& s);

}  // namespace qc
