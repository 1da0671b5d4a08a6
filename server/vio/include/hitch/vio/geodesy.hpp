#pragma once
/// \file
/// WGS84 latitude/longitude <-> local east/north metres about a field origin.
///
/// The local frame is GeographicLib's LocalCartesian (east-north-up, tangent to the WGS84
/// ellipsoid at the origin). hitch works in the plane: to_east_north drops "up" (at the origin's
/// height the tangent-plane drop is d^2 / (2 R), 0.08 m at 1 km), and to_geodetic returns the
/// point at the origin's ellipsoidal height whose tangent-plane east/north are the given ones, so
/// that the two are exact inverses (to about 1e-9 m within a few km).

#include <memory>
#include <optional>

namespace hitch::vio {

/// A WGS84 position.
struct GeodeticPoint {
  double latitude_deg = 0.0;   ///< -90..90, + north.
  double longitude_deg = 0.0;  ///< -180..180, + east.
  double height_m = 0.0;       ///< Above the ellipsoid.
};

/// The field origin that hitch's control runtime and its virtual vehicle use unless configured
/// otherwise (both must agree: the vehicle turns its east/north positions into WGS84 about it and
/// the runtime turns them back). A plausible arable field near Osnabrueck, Lower Saxony: 52.2820 N,
/// 8.0230 E, 60 m above the WGS84 ellipsoid. Paths (e.g. the figure-8) are laid out in metres
/// east/north of it.
inline constexpr GeodeticPoint kDefaultFieldOrigin{52.2820, 8.0230, 60.0};

/// A position in the field's local plane, metres from the origin.
struct EastNorth {
  double east_m = 0.0;
  double north_m = 0.0;
};

/// Converts between WGS84 and the field's east/north plane. Construction allocates; the
/// conversions do not allocate or throw and may run in the control loop. Thread-safe for
/// concurrent conversions (const).
class FieldFrame {
 public:
  /// Throws std::invalid_argument unless the origin is finite, |latitude| < 89.9 deg (the
  /// east/north plane degenerates at the poles), |longitude| <= 180 deg and -1e4 m <= height <=
  /// 1e5 m.
  explicit FieldFrame(const GeodeticPoint& origin);
  ~FieldFrame();
  FieldFrame(FieldFrame&&) noexcept;
  FieldFrame& operator=(FieldFrame&&) noexcept;
  FieldFrame(const FieldFrame&) = delete;
  FieldFrame& operator=(const FieldFrame&) = delete;

  [[nodiscard]] const GeodeticPoint& origin() const noexcept { return origin_; }

  /// East/north of a WGS84 position (taken at the origin's height). nullopt for non-finite
  /// input, |latitude| > 90 or |longitude| > 180 deg.
  [[nodiscard]] std::optional<EastNorth> to_east_north(double latitude_deg,
                                                       double longitude_deg) const noexcept;

  /// WGS84 position (at the origin's height) of a point of the plane. nullopt for non-finite
  /// input or points more than 1000 km from the origin (the plane is a local approximation).
  [[nodiscard]] std::optional<GeodeticPoint> to_geodetic(const EastNorth& point) const noexcept;

 private:
  struct Impl;
  GeodeticPoint origin_;
  std::unique_ptr<Impl> impl_;  // GeographicLib stays out of this header.
};

}  // namespace hitch::vio
