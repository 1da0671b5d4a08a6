#include "shape_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hitch::trajectory::detail {
namespace {

/// Raw moments of points q (relative to the vertex): their number, then the sums of x, y, x^2,
/// xy, y^2, x^3, x^2 y, x y^2, y^3, x^4, x^2 y^2, y^4. Sums over disjoint sets of points add
/// up, so the moments of two legs (and the vertex) are those of each added.
struct FitSums {
  std::array<double, 13> m{};

  void add(const Eigen::Vector2d& q) noexcept {
    const double x = q.x();
    const double y = q.y();
    const double xx = x * x;
    const double yy = y * y;
    const std::array<double, 13> terms{1.0,    x,      y,      xx,      x * y,   yy,     xx * x,
                                       xx * y, x * yy, yy * y, xx * xx, xx * yy, yy * yy};
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += terms[i];
  }
  FitSums& operator+=(const FitSums& other) noexcept {
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += other.m[i];
    return *this;
  }
};

constexpr std::array<double, 3> kFitScales{0.25, 1.0, 4.0};

/// Most points of one side that a fit uses (3.2 m at the default min_spacing_m of 0.05 m): more
/// would cost time and average little more.
constexpr std::size_t kMaxFitPoints = 64;

/// The ends of one side's legs at every kFitScales entry, and the sums up to each end.
struct FitLegs {
  std::array<std::size_t, kFitScales.size()> end{};
  std::array<FitSums, kFitScales.size()> sums{};
};

/// All three legs of one side in one walk (the one at the tolerance itself is walk_leg's).
FitLegs fit_legs(const Walk& walk, double tolerance_m) noexcept {
  FitLegs out;
  std::array<ChordCone, kFitScales.size()> cones{ChordCone(kFitScales[0] * tolerance_m),
                                                 ChordCone(kFitScales[1] * tolerance_m),
                                                 ChordCone(kFitScales[2] * tolerance_m)};
  std::array<bool, kFitScales.size()> open{true, true, true};
  std::size_t still_open = kFitScales.size();
  const auto close = [&](std::size_t i, std::size_t end, const FitSums& sums) {
    open[i] = false;
    out.end[i] = end;
    out.sums[i] = sums;
    --still_open;
  };
  FitSums running;
  double along_m = 0.0;
  const Eigen::Vector2d& b = walk.at(0);
  const std::size_t steps = std::min(walk.max_steps(), kMaxFitPoints);
  for (std::size_t k = 1; k <= steps && still_open > 0; ++k) {
    const Eigen::Vector2d d = walk.at(k) - b;
    for (std::size_t i = 0; i < kFitScales.size(); ++i) {
      if (open[i] && !cones[i].admit(d)) close(i, k - 1, running);
    }
    if (still_open == 0) break;
    const FitSums before = running;
    running.add(d);
    along_m += walk.edge_m(k);
    for (std::size_t i = 0; i < kFitScales.size(); ++i) {
      if (!open[i]) continue;
      // The length cap as walk_leg applies it: the last point within it, at least one.
      if (along_m >= kMaxLegLength_m) {
        close(i, k > 1 ? k - 1 : 1, k > 1 ? before : running);
      } else if (cones[i].stopped()) {
        close(i, k, running);
      }
    }
  }
  for (std::size_t i = 0; i < kFitScales.size(); ++i) {
    if (open[i]) close(i, steps, running);
  }
  return out;
}

/// A fitted circle (centre relative to the vertex, radius), or a line (radius infinity,
/// `centre` a point on it, `normal` its unit normal), with the legs it is fitted to.
struct Shape {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  std::size_t back_end = 0;
  std::size_t ahead_end = 0;
};

/// Taubin's circle fit (G. Taubin, IEEE PAMI 13(11), 1991), in N. Chernov's formulation
/// (Circular and Linear Regression, CRC 2010, and his CircleFitByTaubin): from the central
/// moments Mxx, Mxy, Myy, Mxz, Myz, Mzz of the points (z = x^2 + y^2 about their mean), the
/// root eta of the characteristic cubic A3 eta^3 + A2 eta^2 + A1 eta + A0 nearest 0 (Newton
/// from 0) gives the centre ((Mxz (Myy - eta) - Myz Mxy), (Myz (Mxx - eta) - Mxz Mxy)) / (2 det),
/// det = eta^2 - eta Mz + Mxx Myy - Mxy^2, and the radius sqrt(|centre|^2 + Mz). Unlike Kasa's
/// algebraic fit it is nearly unbiased and stays well conditioned as the points straighten:
/// the centre goes to infinity. Exact for points on a circle however they are spaced. Where the
/// points show no curvature (a radius beyond 1e6 m, or det = 0), the total-least-squares line
/// instead: through their mean, along their principal axis.
Shape fit_circle(const FitSums& sums) noexcept {
  constexpr double kStraight_m = 1e6;
  const auto& s = sums.m;
  const double n = s[0];
  const double mx = s[1] / n;
  const double my = s[2] / n;
  const double ex2 = s[3] / n, exy = s[4] / n, ey2 = s[5] / n;
  const double ex3 = s[6] / n, ex2y = s[7] / n, exy2 = s[8] / n, ey3 = s[9] / n;
  const double ex4 = s[10] / n, ex2y2 = s[11] / n, ey4 = s[12] / n;
  // Central moments (about the mean), expanded from the raw ones.
  const double mxx = ex2 - mx * mx;
  const double myy = ey2 - my * my;
  const double mxy = exy - mx * my;
  const double x3 = ex3 - 3.0 * mx * ex2 + 2.0 * mx * mx * mx;
  const double y3 = ey3 - 3.0 * my * ey2 + 2.0 * my * my * my;
  const double xy2 = exy2 - 2.0 * my * exy - mx * ey2 + 2.0 * mx * my * my;
  const double x2y = ex2y - 2.0 * mx * exy - my * ex2 + 2.0 * my * mx * mx;
  const double x4 = ex4 - 4.0 * mx * ex3 + 6.0 * mx * mx * ex2 - 3.0 * mx * mx * mx * mx;
  const double y4 = ey4 - 4.0 * my * ey3 + 6.0 * my * my * ey2 - 3.0 * my * my * my * my;
  const double x2y2 = ex2y2 - 2.0 * my * ex2y - 2.0 * mx * exy2 + my * my * ex2 + mx * mx * ey2 +
                      4.0 * mx * my * exy - 3.0 * mx * mx * my * my;
  const double mxz = x3 + xy2;
  const double myz = x2y + y3;
  const double mzz = x4 + 2.0 * x2y2 + y4;
  const double mz = mxx + myy;
  const double cov_xy = mxx * myy - mxy * mxy;
  const double var_z = mzz - mz * mz;
  const double a3 = 4.0 * mz;
  const double a2 = -3.0 * mz * mz - mzz;
  const double a1 = var_z * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz;
  const double a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
  double eta = 0.0;
  double value = a0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double slope = a1 + eta * (2.0 * a2 + 3.0 * a3 * eta);
    const double next = eta - value / slope;
    if (next == eta || !std::isfinite(next)) break;
    const double next_value = a0 + next * (a1 + next * (a2 + next * a3));
    if (std::abs(next_value) >= std::abs(value)) break;
    eta = next;
    value = next_value;
  }
  const double det = eta * eta - eta * mz + cov_xy;
  Shape shape;
  if (det != 0.0) {
    const Eigen::Vector2d c((mxz * (myy - eta) - myz * mxy) / (2.0 * det),
                            (myz * (mxx - eta) - mxz * mxy) / (2.0 * det));
    const double radius_m = std::sqrt(c.squaredNorm() + mz);
    if (c.allFinite() && radius_m < kStraight_m) {
      shape.centre = c + Eigen::Vector2d(mx, my);
      shape.radius_m = radius_m;
      return shape;
    }
  }
  shape.centre = Eigen::Vector2d(mx, my);
  const double axis_rad = 0.5 * std::atan2(2.0 * mxy, mxx - myy);  // the largest spread
  shape.normal = Eigen::Vector2d(-std::sin(axis_rad), std::cos(axis_rad));
  shape.radius_m = std::numeric_limits<double>::infinity();
  return shape;
}

/// True if the first `steps` points of `walk` and the edges between them lie within tolerance_m
/// of `shape`. A line's band is convex, so its points suffice; an edge may dip inside a circle
/// as a chord does, so its point nearest the centre is checked too.
bool follows(const Walk& walk, std::size_t steps, const Shape& shape, double tolerance_m) noexcept {
  const Eigen::Vector2d centre = walk.at(0) + shape.centre;
  if (std::isinf(shape.radius_m)) {
    for (std::size_t k = 0; k <= steps; ++k) {
      if (std::abs((walk.at(k) - centre).dot(shape.normal)) > tolerance_m) return false;
    }
    return true;
  }
  for (std::size_t k = 1; k <= steps; ++k) {
    const Eigen::Vector2d& p = walk.at(k);
    if (std::abs((p - centre).norm() - shape.radius_m) > tolerance_m) return false;
    const Eigen::Vector2d& q = walk.at(k - 1);
    const Eigen::Vector2d e = p - q;
    const double f = std::clamp((centre - q).dot(e) / e.squaredNorm(), 0.0, 1.0);
    if (shape.radius_m - (q + f * e - centre).norm() > tolerance_m) return false;
  }
  return true;
}

}  // namespace

double fitted_radius_m(const Walk& behind, const Walk& ahead, double at_least_m,
                       double tolerance_m) noexcept {
  const FitLegs b = fit_legs(behind, tolerance_m);
  const FitLegs a = fit_legs(ahead, tolerance_m);
  constexpr std::size_t kPairs = kFitScales.size() * kFitScales.size();
  std::array<Shape, kPairs> shapes{};
  std::size_t count = 0;
  for (std::size_t i = 0; i < kFitScales.size(); ++i) {
    for (std::size_t j = 0; j < kFitScales.size(); ++j) {
      FitSums sums;
      sums.add(Eigen::Vector2d::Zero());  // the vertex itself
      sums += b.sums[i];
      sums += a.sums[j];
      Shape shape = fit_circle(sums);
      if (!(shape.radius_m > at_least_m)) continue;
      shape.back_end = b.end[i];
      shape.ahead_end = a.end[j];
      shapes[count++] = shape;
    }
  }
  // The flattest first; the first the polyline follows wins.
  std::sort(shapes.begin(), shapes.begin() + count,
            [](const Shape& x, const Shape& y) { return x.radius_m > y.radius_m; });
  for (std::size_t c = 0; c < count; ++c) {
    const Shape& s = shapes[c];
    if (follows(behind, s.back_end, s, tolerance_m) &&
        follows(ahead, s.ahead_end, s, tolerance_m)) {
      return s.radius_m;
    }
  }
  return 0.0;
}

}  // namespace hitch::trajectory::detail
