#pragma once
/// \file
/// `--trajectory FILE` of `hitch sim` and `hitch compare`: a trajectory file in any upload
/// format that hitch::trajectory imports (JSON segments or points, CSV, GeoJSON;
/// docs/trajectories.md), checked with the same limits as an upload to `hitch serve`.

#include <memory>
#include <string>

#include "hitch/control/path/path.hpp"
#include "hitch/trajectory/import_options.hpp"

namespace hitch::app {

/// Largest trajectory file read, bytes (an upload's default limit is 4 MiB).
inline constexpr std::size_t kMaxTrajectoryFileBytes = 64u << 20;

/// An imported trajectory file.
struct TrajectoryFile {
  std::string name;  ///< From the body, else the file's stem.
  std::shared_ptr<const control::Path> path;
};

/// Reads and imports `file_path`. The format comes from the extension (.csv, .geojson, .json;
/// otherwise from the body, as for an upload without a Content-Type); the name hint is the
/// file's stem; a CSV file is an open path (CSV cannot say closed). Throws std::invalid_argument
/// naming --trajectory and the file: when it cannot be read, is larger than
/// kMaxTrajectoryFileBytes, or is rejected, then with every problem on a line of its own
/// ("  line 3: bad_csv: ...").
[[nodiscard]] TrajectoryFile load_trajectory_file(const std::string& file_path,
                                                  const trajectory::ImportOptions& options);

}  // namespace hitch::app
