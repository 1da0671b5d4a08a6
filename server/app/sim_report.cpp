#include "sim_report.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <utility>

#include "summary_json.hpp"
#include "telemetry_log.hpp"

namespace hitch::app {

namespace {

using control::ErrorStats;
using control::RunSummary;
using nlohmann::json;

/// The names of the fault bits of `faults`, as a JSON array.
json fault_array(std::uint32_t faults) {
  json out = json::array();
  for (int bit = 0; bit < runtime::fault::kCount; ++bit) {
    const std::uint32_t b = 1u << bit;
    if ((faults & b) != 0) out.push_back(std::string(runtime::fault::name(b)));
  }
  return out;
}

/// The paper's order of the structures (Table I): centralized best, decentralized worst.
constexpr std::array<std::pair<const char*, const char*>, 3> kPairs{
    {{"centralized", "distributed"},
     {"distributed", "decentralized"},
     {"centralized", "decentralized"}}};

std::string pad_right(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

std::string fraction(int count, int seeds) {
  return std::to_string(count) + "/" + std::to_string(seeds);
}

}  // namespace

SeedRange parse_seed_range(const std::string& text) {
  const auto bad = [&text]() {
    return std::invalid_argument("--seeds must be A-B with integers 0 <= A <= B and at most " +
                                 std::to_string(kMaxSeeds) + " seeds (got '" + text + "')");
  };
  const std::size_t dash = text.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 >= text.size()) throw bad();
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 19 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const std::string a = text.substr(0, dash);
  const std::string b = text.substr(dash + 1);
  if (!digits(a) || !digits(b)) throw bad();
  SeedRange r{std::stoull(a), std::stoull(b)};
  if (r.first > r.last || r.last - r.first >= kMaxSeeds) throw bad();
  return r;
}

json simulation_json(const simulation::SimulationResult& r, const std::string& path_name,
                     const control::Path& path, double start_s_m) {
  return json{
      {"ended", std::string(simulation::to_string(r.end))},
      {"description", simulation::describe_end(r)},
      {"samples", r.samples},
      {"engaged_at_sample", r.engaged_at_sample},
      {"state", std::string(runtime::to_string(r.final_state))},
      {"faults", fault_array(r.final_faults)},
      {"trip_faults", fault_array(r.trip_faults)},
      {"progress_m", r.progress_m},
      {"laps", r.laps},
      {"path", {{"name", path_name}, {"closed", path.closed()}, {"length_m", path.length_m()}}},
      {"start_s_m", start_s_m},
      {"frames_to_controller", r.frames_to_controller},
      {"frames_to_vehicle", r.frames_to_vehicle}};
}

std::vector<RunSummary> mean_over_seeds(const std::vector<RunSummary>& runs) {
  std::vector<RunSummary> means;
  std::vector<int> counts;
  const auto add = [](ErrorStats& sum, const ErrorStats& e) {
    sum.mean_m += e.mean_m;
    sum.max_m += e.max_m;
    sum.samples += e.samples;
  };
  for (const RunSummary& run : runs) {
    auto it = std::find_if(means.begin(), means.end(),
                           [&run](const RunSummary& m) { return m.controller == run.controller; });
    if (it == means.end()) {
      RunSummary m;
      m.controller = run.controller;
      m.solver = run.solver;
      m.scenario = run.scenario;
      m.seed = 0;
      means.push_back(m);
      counts.push_back(0);
      it = means.end() - 1;
    }
    control::TrackingErrors& e = it->metrics.errors;
    const control::TrackingErrors& r = run.metrics.errors;
    add(e.tractor_straight, r.tractor_straight);
    add(e.tractor_curved, r.tractor_curved);
    add(e.trailer_straight, r.trailer_straight);
    add(e.trailer_curved, r.trailer_curved);
    it->metrics.samples += run.metrics.samples;
    it->metrics.solver_failures += run.metrics.solver_failures;
    it->metrics.fallback_commands += run.metrics.fallback_commands;
    it->metrics.bound_violations += run.metrics.bound_violations;
    ++counts[static_cast<std::size_t>(it - means.begin())];
  }
  for (std::size_t i = 0; i < means.size(); ++i) {
    const double n = counts[i];
    control::TrackingErrors& e = means[i].metrics.errors;
    for (ErrorStats* s :
         {&e.tractor_straight, &e.tractor_curved, &e.trailer_straight, &e.trailer_curved}) {
      s->mean_m /= n;
      s->max_m /= n;
    }
  }
  return means;
}

PaperOrder paper_order(const std::vector<RunSummary>& runs) {
  std::map<std::uint64_t, std::map<std::string, const RunSummary*>> by_seed;
  for (const RunSummary& run : runs) by_seed[run.seed][run.controller] = &run;
  PaperOrder order;
  for (const auto& [better, worse] : kPairs) {
    PaperOrder::Pair p{better, worse};
    for (const auto& [seed, structures] : by_seed) {
      const auto b = structures.find(better);
      const auto w = structures.find(worse);
      if (b == structures.end() || w == structures.end()) continue;
      const control::TrackingErrors& eb = b->second->metrics.errors;
      const control::TrackingErrors& ew = w->second->metrics.errors;
      ++p.seeds;
      p.trailer_straight += eb.trailer_straight.mean_m <= ew.trailer_straight.mean_m ? 1 : 0;
      p.trailer_curved += eb.trailer_curved.mean_m <= ew.trailer_curved.mean_m ? 1 : 0;
    }
    order.pairs.push_back(p);
  }
  for (const char* controller : {"centralized", "distributed", "decentralized"}) {
    PaperOrder::TrailerVsTractor t{controller};
    for (const auto& [seed, structures] : by_seed) {
      const auto it = structures.find(controller);
      if (it == structures.end()) continue;
      const control::TrackingErrors& e = it->second->metrics.errors;
      ++t.seeds;
      t.count += e.trailer_straight.mean_m <= e.tractor_straight.mean_m ? 1 : 0;
    }
    order.straights.push_back(t);
  }
  return order;
}

std::string format_paper_order(const PaperOrder& order) {
  std::string out =
      "The paper's ordering of the trailer errors (centralized <= distributed <= "
      "decentralized): seeds where it holds\n";
  out += "  " + pad_right("pair", 30) + "  " + pad_right("trailer straight", 16) +
         "  trailer curved\n";
  for (const PaperOrder::Pair& p : order.pairs) {
    out += "  " + pad_right(p.better + " <= " + p.worse, 30) + "  " +
           pad_right(fraction(p.trailer_straight, p.seeds), 16) + "  " +
           fraction(p.trailer_curved, p.seeds) + "\n";
  }
  out +=
      "Trailer at least as good as its tractor on straights (mean errors; the paper: all three): "
      "seeds where it holds\n";
  for (const PaperOrder::TrailerVsTractor& t : order.straights) {
    out += "  " + pad_right(t.controller, 30) + "  " + fraction(t.count, t.seeds) + "\n";
  }
  return out;
}

json seeds_json(const json& runs, const SeedRange& seeds, const std::vector<RunSummary>& means,
                const PaperOrder& order) {
  json mean = json::array();
  for (const RunSummary& m : means) {
    int n = 0;
    for (const PaperOrder::TrailerVsTractor& t : order.straights) {
      if (t.controller == m.controller) n = t.seeds;
    }
    mean.push_back(json{{"controller", m.controller},
                        {"seeds", n},
                        {"samples", m.metrics.samples},
                        {"errors_m", to_json(m).at("errors_m")}});
  }
  json pairs = json::array();
  for (const PaperOrder::Pair& p : order.pairs) {
    pairs.push_back(json{{"better", p.better},
                         {"worse", p.worse},
                         {"seeds", p.seeds},
                         {"trailer_straight", p.trailer_straight},
                         {"trailer_curved", p.trailer_curved}});
  }
  json straights = json::array();
  for (const PaperOrder::TrailerVsTractor& t : order.straights) {
    straights.push_back(json{{"controller", t.controller}, {"seeds", t.seeds}, {"count", t.count}});
  }
  json out = runs;
  out["seeds"] = json{{"first", seeds.first}, {"last", seeds.last}};
  out["mean"] = std::move(mean);
  out["paper_order"] = json{{"pairs", std::move(pairs)},
                            {"trailer_at_least_tractor_on_straights", std::move(straights)}};
  return out;
}

}  // namespace hitch::app
