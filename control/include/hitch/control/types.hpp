#pragma once
/// \file
/// Value types shared by every part of hitch::control: vehicle geometry, slip parameters, the
/// six-state layout and steering inputs. Positions are in a local east/north frame in metres,
/// yaw angles in radians counter-clockwise from east, steering angles in radians.

#include <Eigen/Core>
#include <cstdint>

namespace hitch::control {

/// Fixed geometry of the tractor-trailer (paper, section II).
struct VehicleGeometry {
  double tractor_wheelbase_m = 1.4;  ///< L_t: front axle to rear axle of the tractor.
  double trailer_drawbar_m = 1.3;    ///< L_i: hitch (drawbar connection) to trailer axle centre.
  double hitch_offset_m = 1.1;       ///< L_d: tractor rear axle to the hitch point, behind it.
};

/// The three slip/effectiveness parameters of the prediction model. Nominal 1.
struct SlipParameters {
  double mu = 1.0;     ///< Longitudinal slip: effective speed is mu * v.
  double kappa = 1.0;  ///< Tractor steering effectiveness: effective angle kappa * delta_t.
  double eta = 1.0;    ///< Trailer steering effectiveness: effective angle eta * delta_i.
};

/// Indices into the six-state vector x = (x_t, y_t, psi_t, x_i, y_i, psi_i).
/// t = tractor rear-axle centre, i = trailer axle centre.
enum StateIndex : int { kXt = 0, kYt = 1, kPsiT = 2, kXi = 3, kYi = 4, kPsiI = 5 };
/// Indices into the input vector u = (delta_t, delta_i).
enum InputIndex : int { kDeltaT = 0, kDeltaI = 1 };

inline constexpr int kStateDim = 6;
inline constexpr int kInputDim = 2;

using State = Eigen::Matrix<double, kStateDim, 1>;
using Input = Eigen::Matrix<double, kInputDim, 1>;

/// A planar pose: position in metres, heading in radians.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// Steering command for both actuators, radians. delta_t: tractor front wheels, positive turns
/// the tractor left. delta_i: trailer axle, positive turns the trailer left (paper's sign, see
/// model/tractor_trailer_model.hpp).
struct SteeringCommand {
  double tractor_rad = 0.0;
  double trailer_rad = 0.0;
};

/// Physical steering limits (paper, eq. 9).
struct SteeringLimits {
  double tractor_max_rad = 35.0 * 3.14159265358979323846 / 180.0;
  double trailer_max_rad = 25.0 * 3.14159265358979323846 / 180.0;
};

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace hitch::control
