#pragma once
// Private: the problem collector, number formatting for messages, and the parsed (not yet
// validated) form of an upload shared by the format readers and the geometry checks.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hitch/trajectory/import_options.hpp"
#include "hitch/trajectory/trajectory.hpp"

namespace hitch::trajectory::detail {

/// Collects up to kMaxProblems problems and counts the rest.
class ProblemList {
 public:
  void add(std::string code, std::string message, std::optional<std::size_t> index = {},
           std::optional<std::size_t> line = {});
  [[nodiscard]] bool empty() const noexcept { return problems_.empty(); }
  [[nodiscard]] std::size_t total() const noexcept { return problems_.size() + omitted_; }
  /// Moves the problems into `result`.
  void move_into(ImportResult& result);

 private:
  std::vector<Problem> problems_;
  std::size_t omitted_ = 0;
};

/// `value` with `decimals` digits after the point, locale-independent ("12.30").
std::string fixed(double value, int decimals);
/// `value` and `limit` as fixed(.., decimals), with more decimals where needed so that they
/// differ ("0.0499999 m < 0.0500000 m" rather than "0.050 m < 0.050 m").
std::pair<std::string, std::string> fixed_pair(double value, double limit, int decimals);
/// Shortest text that reads back as exactly `value` ("0.1", "1e-07"); -0 prints as "0".
void append_shortest(std::string& out, double value);
std::string shortest(double value);
/// 1-based line of byte `offset` of `body`.
std::size_t line_of(std::string_view body, std::size_t offset) noexcept;

/// Where a point came from, for messages.
struct PointSource {
  std::size_t line = 0;  ///< CSV line, 1-based; 0 if not CSV.
  bool geodetic = false;
  double longitude_deg = 0.0;
  double latitude_deg = 0.0;
};

/// One segment as uploaded (numbers checked for type, finiteness and range).
struct SegmentSpec {
  bool arc = false;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();   ///< Lines.
  Eigen::Vector2d end_m = Eigen::Vector2d::Zero();     ///< Lines.
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< Arcs.
  double radius_m = 0.0;                               ///< Arcs, > 0.
  double start_angle_deg = 0.0;                        ///< Arcs.
  double sweep_deg = 0.0;                              ///< Arcs, 0 < |sweep| <= 360.
};

/// An upload after parsing: points or segments, in field metres.
struct ParsedTrajectory {
  std::optional<std::string> name;
  std::optional<bool> closed;
  bool closed_inferred = false;  ///< GeoJSON: the last point repeats the first.
  bool segments_form = false;
  std::vector<Eigen::Vector2d> points_m;
  std::vector<PointSource> sources;  ///< Parallel to points_m.
  std::vector<SegmentSpec> segments;
};

/// "point 17 (x 12.30, y 4.50)", with "line 19: " before it for CSV and the WGS84 position
/// for geodetic points.
std::string describe_point(const ParsedTrajectory& parsed, std::size_t index);

/// Checks a field position (metres) for finiteness and max_coordinate_abs_m; reports
/// not_finite / bad_value naming `what` and returns false if it fails.
bool check_field_xy(double x_m, double y_m, const std::string& what, const ImportOptions& options,
                    ProblemList& problems, std::optional<std::size_t> index,
                    std::optional<std::size_t> line = {});

/// Converts a WGS84 position to field metres, reporting bad_value (range) / not_finite.
std::optional<Eigen::Vector2d> geodetic_to_field(double longitude_deg, double latitude_deg,
                                                 const vio::FieldFrame& frame,
                                                 const std::string& what, ProblemList& problems,
                                                 std::optional<std::size_t> index,
                                                 std::optional<std::size_t> line = {});

/// Checks a name (from the body or a hint): UTF-8, no control characters, 1..kMaxNameBytes.
bool check_name(std::string_view name, std::string_view what, ProblemList& problems);

}  // namespace hitch::trajectory::detail
