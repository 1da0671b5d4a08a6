#pragma once
/// \file
/// `hitch sim` and `hitch compare`: simulated runs of the shipped control loop against the
/// virtual vehicle (hitch::simulation), printed as the paper's Tables I and II.

#include "cli.hpp"

namespace hitch::app {

/// One run of `args.controller`: Tables I and II and the estimator on stdout, how the run
/// ended, --json (the summary with its "simulation" object) and --csv. Returns the exit code;
/// throws std::invalid_argument for bad arguments or output files (before anything runs).
[[nodiscard]] int run_sim(const RunArgs& args);

/// The three structures on one seed (--seed) or on every seed of --seeds A-B, next to the
/// paper's figures; with --seeds also per-seed rows, the means and the paper's ordering
/// (sim_report.hpp). Returns the exit code; throws as run_sim.
[[nodiscard]] int run_compare(const RunArgs& args);

}  // namespace hitch::app
