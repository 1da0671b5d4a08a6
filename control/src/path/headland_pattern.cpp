#include "hitch/control/path/headland_pattern.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hitch::control {
namespace {

enum class TurnKind { kBulb, kUTurn, kFlat };

/// w within this of 2 r is a U-turn (w = 2 r up to rounding).
constexpr double kUTurnTolerance_m = 1e-9;

TurnKind turn_kind(double spacing_m, double radius_m) noexcept {
  const double excess_m = spacing_m - 2.0 * radius_m;
  if (std::abs(excess_m) <= kUTurnTolerance_m) return TurnKind::kUTurn;
  return excess_m < 0.0 ? TurnKind::kBulb : TurnKind::kFlat;
}

/// beta of the bulb turn: cos(beta) = (w + 2 r) / (4 r).
double bulb_beta_rad(double spacing_m, double radius_m) noexcept {
  return std::acos((spacing_m + 2.0 * radius_m) / (4.0 * radius_m));
}

[[noreturn]] void invalid(const std::string& field, const std::string& rule, double value) {
  throw std::invalid_argument("HeadlandPatternOptions." + field + " " + rule + " (got " +
                              std::to_string(value) + ")");
}

double angle_of(const Eigen::Vector2d& v) noexcept { return std::atan2(v.y(), v.x()); }

ArcSegment arc(const Eigen::Vector2d& center_m, double radius_m, const Eigen::Vector2d& start_m,
               double sweep_rad) noexcept {
  ArcSegment a;
  a.center_m = center_m;
  a.radius_m = radius_m;
  a.start_angle_rad = angle_of(start_m - center_m);
  a.sweep_rad = sweep_rad;
  return a;
}

/// Appends turn k from `end_m` (heading h) to end_m + w n (the header comment's turn frame).
void append_turn(const HeadlandPatternOptions& o, const Eigen::Vector2d& end_m,
                 const Eigen::Vector2d& h, const Eigen::Vector2d& n,
                 std::vector<PathSegment>& segments) {
  const double r = o.turn_radius_m;
  const double w = o.pass_spacing_m;
  const double s = h.x() * n.y() - h.y() * n.x() > 0.0 ? 1.0 : -1.0;  // n left of h: +1
  const auto at = [&](double x, double y) -> Eigen::Vector2d { return end_m + x * h + y * n; };
  switch (turn_kind(w, r)) {
    case TurnKind::kBulb: {
      const double beta = bulb_beta_rad(w, r);
      const Eigen::Vector2d c1 = at(0.0, -r);
      const Eigen::Vector2d c2 = at(2.0 * r * std::sin(beta), 0.5 * w);
      const Eigen::Vector2d c3 = at(0.0, w + r);
      segments.emplace_back(arc(c1, r, end_m, -s * beta));
      segments.emplace_back(arc(c2, r, 0.5 * (c1 + c2), s * (kPi + 2.0 * beta)));
      segments.emplace_back(arc(c3, r, 0.5 * (c2 + c3), -s * beta));
      return;
    }
    case TurnKind::kUTurn: segments.emplace_back(arc(at(0.0, r), r, end_m, s * kPi)); return;
    case TurnKind::kFlat:
      segments.emplace_back(arc(at(0.0, r), r, end_m, s * 0.5 * kPi));
      segments.emplace_back(LineSegment{at(r, r), at(r, w - r)});
      segments.emplace_back(arc(at(0.0, w - r), r, at(r, w - r), s * 0.5 * kPi));
      return;
  }
}

}  // namespace

void HeadlandPatternOptions::validate() const {
  if (passes < 1 || passes > 2000) invalid("passes", "must be within 1..2000", double(passes));
  if (!std::isfinite(pass_length_m) || !(pass_length_m >= kMinPatternPiece_m)) {
    invalid("pass_length_m", "must be finite and >= 0.05 m", pass_length_m);
  }
  if (!std::isfinite(pass_spacing_m) || !(pass_spacing_m > 0.0)) {
    invalid("pass_spacing_m", "must be finite and > 0", pass_spacing_m);
  }
  if (!std::isfinite(turn_radius_m) || !(turn_radius_m > 0.0)) {
    invalid("turn_radius_m", "must be finite and > 0", turn_radius_m);
  }
  if (!std::isfinite(start.x_m) || !std::isfinite(start.y_m) || !std::isfinite(start.yaw_rad)) {
    throw std::invalid_argument("HeadlandPatternOptions.start must be finite");
  }
  if (side != PatternSide::kLeft && side != PatternSide::kRight) {
    invalid("side", "must be kLeft or kRight", double(static_cast<int>(side)));
  }
  const double w = pass_spacing_m;
  const double r = turn_radius_m;
  switch (turn_kind(w, r)) {
    case TurnKind::kBulb:
      if (r * bulb_beta_rad(w, r) < kMinPatternPiece_m) {
        invalid("pass_spacing_m",
                "is just below 2 turn_radius_m: the bulb turn's end arcs would be shorter than "
                "0.05 m; make it 2 turn_radius_m (a U-turn) or smaller",
                w);
      }
      break;
    case TurnKind::kFlat:
      if (w - 2.0 * r < kMinPatternPiece_m) {
        invalid("pass_spacing_m",
                "is just above 2 turn_radius_m: the flat turn's straight would be shorter than "
                "0.05 m; make it 2 turn_radius_m (a U-turn) or larger",
                w);
      }
      break;
    case TurnKind::kUTurn: break;
  }
}

double HeadlandPatternOptions::turn_length_m() const {
  validate();
  const double w = pass_spacing_m;
  const double r = turn_radius_m;
  switch (turn_kind(w, r)) {
    case TurnKind::kBulb: return r * (kPi + 4.0 * bulb_beta_rad(w, r));
    case TurnKind::kUTurn: return kPi * r;
    case TurnKind::kFlat: return kPi * r + (w - 2.0 * r);
  }
  return 0.0;
}

Path make_headland_pattern(const HeadlandPatternOptions& options) {
  options.validate();
  const Eigen::Vector2d p0(options.start.x_m, options.start.y_m);
  const Eigen::Vector2d u(std::cos(options.start.yaw_rad), std::sin(options.start.yaw_rad));
  const Eigen::Vector2d left(-u.y(), u.x());
  const Eigen::Vector2d n = options.side == PatternSide::kLeft ? left : Eigen::Vector2d(-left);
  const double length = options.pass_length_m;
  const double w = options.pass_spacing_m;
  std::vector<PathSegment> segments;
  for (std::size_t k = 0; k < options.passes; ++k) {
    const Eigen::Vector2d near = p0 + static_cast<double>(k) * w * n;
    const Eigen::Vector2d far = near + length * u;
    const bool forward = k % 2 == 0;
    const Eigen::Vector2d start = forward ? near : far;
    const Eigen::Vector2d end = forward ? far : near;
    segments.emplace_back(LineSegment{start, end});
    if (k + 1 < options.passes) {
      append_turn(options, end, forward ? u : Eigen::Vector2d(-u), n, segments);
    }
  }
  return Path::from_segments(std::move(segments), /*closed=*/false);
}

}  // namespace hitch::control
