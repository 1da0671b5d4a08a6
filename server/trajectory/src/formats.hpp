#pragma once
// Private: the four format readers. Each parses `body` into `parsed` (field metres) and checks
// syntax, types, finiteness and coordinate ranges; geometry is checked afterwards
// (geometry_checks.hpp). Each returns false when it added problems.

#include <string_view>

#include "hitch/vio/geodesy.hpp"
#include "problems.hpp"

namespace hitch::trajectory::detail {

bool read_json_segments(std::string_view body, const ImportOptions& options,
                        ParsedTrajectory& parsed, ProblemList& problems);

bool read_json_points(std::string_view body, const ImportOptions& options,
                      const vio::FieldFrame& frame, ParsedTrajectory& parsed,
                      ProblemList& problems);

bool read_csv(std::string_view body, const ImportOptions& options, const vio::FieldFrame& frame,
              ParsedTrajectory& parsed, ProblemList& problems);

bool read_geojson(std::string_view body, const ImportOptions& options, const vio::FieldFrame& frame,
                  ParsedTrajectory& parsed, ProblemList& problems);

}  // namespace hitch::trajectory::detail
