#pragma once
/// \file
/// Interior-point backend on Ipopt 3.11 (the converged reference). No Ipopt type appears here.
///
/// Ipopt 3.11 with MUMPS is not thread-safe: every call into Ipopt, from any IpoptSolver in the
/// process, is serialised behind one process-wide mutex inside ipopt_solver.cpp.

#include <cstdint>
#include <memory>

#include "hitch/control/solvers/ocp_solver.hpp"

namespace hitch::control {

/// Which Hessian of the Lagrangian Ipopt gets.
enum class HessianMode : std::uint8_t {
  kExact,        ///< Cost Hessian plus sum_k lambda_k^T d^2F/dz^2 (nested forward AD).
  kGaussNewton,  ///< Cost Hessian only (constant); converges to the same optimum, more slowly.
};

struct IpoptOptions {
  int max_iterations = 100;
  double tolerance = 1e-8;             ///< Ipopt `tol`.
  double acceptable_tolerance = 1e-6;  ///< Ipopt `acceptable_tol`.
  /// Gauss-Newton by default: on the CeNMPC lap it takes about one more iteration per sample
  /// than the exact Hessian but each iteration is cheaper, and the median solve is ~25% faster
  /// (docs/benchmarks.md). Both reach the same optimum (tests).
  HessianMode hessian = HessianMode::kGaussNewton;
  bool warm_start = true;  ///< Primal and dual warm start from the shifted previous solution.
  int print_level = 0;     ///< Ipopt `print_level` (0 = silent).
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

class IpoptSolver final : public OcpSolver {
 public:
  /// Validates both; throws std::invalid_argument on bad configuration.
  IpoptSolver(OcpDefinition definition, const IpoptOptions& options);
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  /// Allocates inside Ipopt: this backend is the reference, not the real-time path.
  SolveResult solve(const OcpData& data, OcpSolution& solution) noexcept override;
  std::string_view name() const noexcept override { return "ipopt"; }
  const OcpDefinition& definition() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::control
