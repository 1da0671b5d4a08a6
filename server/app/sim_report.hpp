#pragma once
/// \file
/// What `hitch sim` and `hitch compare` report besides Tables I and II (summary_json.hpp): how
/// a simulated run ended (JSON), and over a range of seeds (`compare --seeds A-B`) the mean of
/// Table I and how often the paper's ordering holds.
///
/// `compare --seeds --json` writes (errors in m, as in summary_json.hpp):
/// ```
/// {"runs": [summary, ...],                      // every structure on every seed
///  "seeds": {"first": 1, "last": 10},
///  "mean": [{"controller": "centralized", "seeds": 10, "samples": 17650,
///            "errors_m": {...}}, ...],          // mean / max: the seeds' means of each
///  "paper_order": {
///    "pairs": [{"better": "centralized", "worse": "distributed", "seeds": 10,
///               "trailer_straight": 7, "trailer_curved": 10}, ...],
///    "trailer_at_least_tractor_on_straights": [{"controller": "centralized", "seeds": 10,
///                                               "count": 0}, ...]}}
/// ```

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/control/path/path.hpp"
#include "hitch/simulation/run.hpp"

namespace hitch::app {

/// `--seeds A-B`: every seed from first to last, both included.
struct SeedRange {
  std::uint64_t first = 1;
  std::uint64_t last = 1;
};

/// Most seeds one `compare --seeds` runs.
inline constexpr std::uint64_t kMaxSeeds = 1000;

/// Parses "A-B" (decimal digits, A <= B, at most kMaxSeeds seeds). Throws std::invalid_argument
/// "--seeds must be A-B with integers 0 <= A <= B and at most 1000 seeds (got 'x')".
[[nodiscard]] SeedRange parse_seed_range(const std::string& text);

/// The `"simulation"` object of `sim --json` and of each `compare --json` run: how the run
/// ended and on which path, e.g. {"ended": "laps_completed", "description": "...",
/// "samples": 1790, "engaged_at_sample": 12, "state": "engaged", "faults": [],
/// "trip_faults": [], "progress_m": 160.2, "laps": 1.0, "path": {"name": "figure-8",
/// "closed": true, "length_m": 160.1}, "start_s_m": 5, "frames_to_controller": 8950,
/// "frames_to_vehicle": 5370}.
[[nodiscard]] nlohmann::json simulation_json(const simulation::SimulationResult& result,
                                             const std::string& path_name,
                                             const control::Path& path, double start_s_m);

/// Per structure (in order of first appearance), Table I averaged over the runs' seeds: each
/// ErrorStats' mean_m and max_m is the mean of the runs' values, samples their sum; the
/// metrics' samples the sum; seed 0, timing empty.
[[nodiscard]] std::vector<control::RunSummary> mean_over_seeds(
    const std::vector<control::RunSummary>& runs);

/// How often the paper's ordering holds over the seeds of `runs` (Table I: the trailer's mean
/// errors centralized <= distributed <= decentralized; each trailer at most its tractor on
/// straights).
struct PaperOrder {
  struct Pair {
    std::string better, worse;  ///< Structures: better <= worse in the paper.
    int seeds = 0;              ///< Seeds that ran both.
    int trailer_straight = 0;   ///< Seeds with better's trailer straight mean <= worse's.
    int trailer_curved = 0;
  };
  struct TrailerVsTractor {
    std::string controller;
    int seeds = 0;
    int count = 0;  ///< Seeds with trailer straight mean <= tractor straight mean.
  };
  std::vector<Pair> pairs;  ///< centralized-distributed, distributed-decentralized, c-d.
  std::vector<TrailerVsTractor> straights;
};
[[nodiscard]] PaperOrder paper_order(const std::vector<control::RunSummary>& runs);

/// The two tables of `order` as fixed-width text. Ends with a newline.
[[nodiscard]] std::string format_paper_order(const PaperOrder& order);

/// The `compare --seeds --json` object (file comment); `runs` as compare_to_json() writes
/// them, with their "simulation" objects added by the caller.
[[nodiscard]] nlohmann::json seeds_json(const nlohmann::json& runs, const SeedRange& seeds,
                                        const std::vector<control::RunSummary>& means,
                                        const PaperOrder& order);

}  // namespace hitch::app
