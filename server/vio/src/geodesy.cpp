#include "hitch/vio/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <stdexcept>

namespace hitch::vio {

struct FieldFrame::Impl {
  explicit Impl(const GeodeticPoint& origin)
      : local(origin.latitude_deg, origin.longitude_deg, origin.height_m) {}
  GeographicLib::LocalCartesian local;  // WGS84 by default
};

namespace {
constexpr double kMaxOriginLatitudeDeg = 89.9;
constexpr double kMaxPlaneDistanceM = 1.0e6;
}  // namespace

FieldFrame::FieldFrame(const GeodeticPoint& origin) : origin_(origin) {
  if (!std::isfinite(origin.latitude_deg) || !std::isfinite(origin.longitude_deg) ||
      !std::isfinite(origin.height_m)) {
    throw std::invalid_argument("field origin: latitude, longitude and height must be finite");
  }
  if (std::abs(origin.latitude_deg) >= kMaxOriginLatitudeDeg) {
    throw std::invalid_argument("field origin: |latitude| must be below 89.9 deg");
  }
  if (std::abs(origin.longitude_deg) > 180.0) {
    throw std::invalid_argument("field origin: |longitude| must be at most 180 deg");
  }
  if (origin.height_m < -1.0e4 || origin.height_m > 1.0e5) {
    throw std::invalid_argument("field origin: height must be within -1e4..1e5 m");
  }
  impl_ = std::make_unique<Impl>(origin);
}

FieldFrame::~FieldFrame() = default;
FieldFrame::FieldFrame(FieldFrame&&) noexcept = default;
FieldFrame& FieldFrame::operator=(FieldFrame&&) noexcept = default;

std::optional<EastNorth> FieldFrame::to_east_north(double latitude_deg,
                                                   double longitude_deg) const noexcept {
  if (!std::isfinite(latitude_deg) || !std::isfinite(longitude_deg) ||
      std::abs(latitude_deg) > 90.0 || std::abs(longitude_deg) > 180.0) {
    return std::nullopt;
  }
  double east_m = 0.0;
  double north_m = 0.0;
  double up_m = 0.0;
  impl_->local.Forward(latitude_deg, longitude_deg, origin_.height_m, east_m, north_m, up_m);
  return EastNorth{east_m, north_m};
}

std::optional<GeodeticPoint> FieldFrame::to_geodetic(const EastNorth& point) const noexcept {
  if (!std::isfinite(point.east_m) || !std::isfinite(point.north_m) ||
      std::hypot(point.east_m, point.north_m) > kMaxPlaneDistanceM) {
    return std::nullopt;
  }
  // Find the point at the origin's height whose tangent-plane coordinates are (east, north):
  // fixed-point iteration on "up". Each step shrinks the error by about d / R (1e-4 at 600 m).
  double up_m = 0.0;
  GeodeticPoint result{0.0, 0.0, origin_.height_m};
  for (int i = 0; i < 6; ++i) {
    double height_m = 0.0;
    impl_->local.Reverse(point.east_m, point.north_m, up_m, result.latitude_deg,
                         result.longitude_deg, height_m);
    double east_m = 0.0;
    double north_m = 0.0;
    impl_->local.Forward(result.latitude_deg, result.longitude_deg, origin_.height_m, east_m,
                         north_m, up_m);
  }
  double height_m = 0.0;
  impl_->local.Reverse(point.east_m, point.north_m, up_m, result.latitude_deg, result.longitude_deg,
                       height_m);
  result.height_m = origin_.height_m;
  return result;
}

}  // namespace hitch::vio
