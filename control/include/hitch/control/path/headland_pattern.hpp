#pragma once
/// \file
/// A field pattern: parallel passes joined by headland turns, as an open path of lines and arcs.
///
/// Frame: the pattern's own axes are u, the heading of the first pass, and n, the unit normal
/// towards the side the pattern works to (n = left normal of u for kLeft, right normal for
/// kRight). Pass k (k = 0 .. passes - 1) is the line at offset k w along n (w = pass_spacing_m),
/// of length L = pass_length_m, driven along +u for even k and -u for odd k:
///   even k: from P0 + k w n to P0 + L u + k w n;   odd k: from P0 + L u + k w n to P0 + k w n,
/// P0 the start position. These end points are computed directly, not accumulated.
///
/// Turn k joins the end E of pass k (heading h = +-u) to the start E + w n of pass k + 1
/// (heading -h). In the turn's frame, x along h and y along n (so the next pass lies at y = w,
/// heading -x), with radius r = turn_radius_m and s = +1 if n is to the left of h, -1 if to the
/// right (turning towards the next pass is a left turn for s = +1):
///
/// - w < 2 r: a bulb (omega) turn, all three arcs of radius r and tangent:
///     1. away from the next pass, centre C1 = (0, -r), sweep -s beta;
///     2. towards it, centre C2 = (2 r sin(beta), w / 2), sweep +s (pi + 2 beta);
///     3. away again, centre C3 = (0, w + r), sweep -s beta, ending at (0, w) heading -x.
///   The pattern is symmetric about y = w / 2, so C2 lies on it; arcs 1 and 2 touch, so
///   |C1 C2| = 2 r: (2 r sin(beta))^2 + (w / 2 + r)^2 = 4 r^2, that is
///     cos(beta) = (w + 2 r) / (4 r),   0 < beta < 60 deg.
///   The joints are the midpoints of C1 C2 and C2 C3. Length r (pi + 4 beta); the bulb reaches
///   r + 2 r sin(beta) beyond the pass ends and r - w / 2 beyond pass k on the far side from n.
/// - w = 2 r: a U-turn, one half circle centred (0, r), sweep s pi. Length pi r.
/// - w > 2 r: a flat turn, a quarter circle centred (0, r) (sweep s pi / 2), a line from (r, r)
///   to (r, w - r) and a quarter circle centred (0, w - r) (sweep s pi / 2). Length pi r + w - 2 r.
///
/// Total length: passes L + (passes - 1) T, with T the turn's length above. For the defaults
/// (8 passes of 40 m, w = 3 m, r = 4 m): beta = acos(11 / 16) = 46.57 deg, T = 25.571 m,
/// 498.993 m in all.

#include <cstddef>
#include <cstdint>

#include "hitch/control/path/path.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Shortest piece (line or arc) the pattern may contain, m: the trajectory importer's default
/// least segment length (min_spacing_m), so that an export of the pattern is accepted.
inline constexpr double kMinPatternPiece_m = 0.05;

/// The side of the first pass that the following passes lie on.
enum class PatternSide : std::uint8_t {
  kLeft,   ///< Each pass to the left of the first pass's heading (north for a start heading east).
  kRight,  ///< To the right.
};

/// Geometry of a headland pattern (the header comment derives it).
struct HeadlandPatternOptions {
  std::size_t passes = 8;                 ///< Number of passes, 1..2000.
  double pass_length_m = 40.0;            ///< L: length of every pass, m, >= kMinPatternPiece_m.
  double pass_spacing_m = 3.0;            ///< w: distance between neighbouring passes, m, > 0.
  double turn_radius_m = 4.0;             ///< r: radius of every turn arc, m, > 0.
  PatternSide side = PatternSide::kLeft;  ///< Where the passes after the first one lie.
  /// Start of the first pass: position (m) and heading (rad, counter-clockwise from east).
  Pose2 start{0.0, 0.0, 0.0};

  /// Throws std::invalid_argument naming the field unless: passes is within 1..2000; the
  /// lengths are finite and > 0; pass_length_m >= kMinPatternPiece_m; the start is finite; and no
  /// turn piece is shorter than kMinPatternPiece_m (only possible with w near 2 r: the bulb's
  /// end arcs r beta or the flat turn's line w - 2 r; w = 2 r exactly is a U-turn).
  void validate() const;

  /// The length of one turn, m (T in the header comment). Validates first.
  [[nodiscard]] double turn_length_m() const;
};

/// The open path of the pattern: pass 0, turn 0, pass 1, ..., pass passes - 1 (LineSegment
/// passes, ArcSegment turns, and the LineSegment of a flat turn), tangent at every joint and
/// built with Path::from_segments. Validates `options` (std::invalid_argument).
Path make_headland_pattern(const HeadlandPatternOptions& options = {});

}  // namespace hitch::control
