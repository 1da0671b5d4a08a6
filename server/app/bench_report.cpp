// `hitch bench`'s report: the timing goals, the text tables and the JSON (bench.hpp).
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "bench_results.hpp"

namespace hitch::app::bench_detail {
namespace {
// ---------------------------------------------------------------------------------------------
// Goals

double ratio(double numerator, double denominator) {
  return denominator > 0.0 ? numerator / denominator : kNaN;
}

/// Smallest ratio of overall medians over every agent (other / rti), or empty.
std::optional<double> min_ratio(const std::vector<StructureTimes>& all, bool paper) {
  std::optional<double> lowest;
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) {
      double other_s = kNaN;
      if (paper) {
        const auto* row = control::find_paper_table_ii(a.agent);
        if (row != nullptr) other_s = row->overall_ms * kSPerMs;
      } else if (t.ipopt) {
        const AgentTimingSummary* ip = find_agent(*t.ipopt, a.agent);
        if (ip != nullptr) other_s = ip->overall.median_s;
      }
      const double r = ratio(other_s, a.overall.median_s);
      if (std::isfinite(r) && (!lowest || r < *lowest)) lowest = r;
    }
  }
  return lowest;
}

const AgentTimingSummary* find_in(const std::vector<StructureTimes>& all, AgentId id) {
  for (const StructureTimes& t : all) {
    if (const AgentTimingSummary* a = find_agent(t.rti, id)) return a;
  }
  return nullptr;
}

/// Largest overall median at N = 120 over both scaling series (riccati), us.
std::optional<double> long_horizon_us(const std::vector<ScalingRow>& rows) {
  std::optional<double> worst;
  for (const ScalingRow& r : rows) {
    if (r.qp != RtiQpMethod::kRiccati || r.horizon_steps != kGoalLongHorizonSteps) continue;
    const double v = r.times.overall.median_s * kUsPerS;
    if (!worst || v > *worst) worst = v;
  }
  return worst;
}

}  // namespace

std::vector<Goal> evaluate_goals(const std::vector<StructureTimes>& all,
                                 const std::vector<ScalingRow>& scaling) {
  std::vector<Goal> goals;
  const AgentTimingSummary* ce = find_in(all, AgentId::kCentralized);
  auto us = [](const AgentTimingSummary* a, TimingStats AgentTimingSummary::*phase) {
    return a != nullptr ? std::optional<double>((a->*phase).median_s * kUsPerS) : std::nullopt;
  };
  goals.push_back({"CeNMPC prepare+feedback median, us", us(ce, &AgentTimingSummary::overall),
                   kGoalCentralizedStep_us, Goal::Kind::kAtMost});
  goals.push_back({"CeNMPC feedback median, us", us(ce, &AgentTimingSummary::feedback),
                   kGoalCentralizedFeedback_us, Goal::Kind::kAtMost});
  for (const AgentId id : {AgentId::kDecentralizedTractor, AgentId::kDecentralizedTrailer}) {
    goals.push_back({std::string(control::to_string(id)) + " prepare+feedback median, us",
                     us(find_in(all, id), &AgentTimingSummary::overall), kGoalDecentralizedAgent_us,
                     Goal::Kind::kAtMost});
  }
  goals.push_back({"ipopt/rti of the overall medians, lowest over the agents",
                   min_ratio(all, false), kGoalIpoptOverRti, Goal::Kind::kAtLeast});
  goals.push_back({"paper/rti of the overall medians, lowest over the agents", min_ratio(all, true),
                   kGoalPaperOverRti, Goal::Kind::kGreater});
  goals.push_back({"CeNMPC N = 120 prepare+feedback median (riccati, worse series), us",
                   long_horizon_us(scaling), kGoalLongHorizon_us, Goal::Kind::kAtMost});
  return goals;
}
namespace {

// ---------------------------------------------------------------------------------------------
// Text output

/// Right-aligned number with `decimals`, "-" for NaN.
std::string cell(double v, int width, int decimals) {
  char buf[48];
  if (std::isnan(v)) {
    std::snprintf(buf, sizeof buf, "%*s", width, "-");
  } else {
    std::snprintf(buf, sizeof buf, "%*.*f", width, decimals, v);
  }
  return buf;
}

std::string left(std::string_view text, int width) {
  std::string s(text);
  if (static_cast<int>(s.size()) < width) s.append(static_cast<std::size_t>(width) - s.size(), ' ');
  return s + "  ";
}

std::string stats_cells(const TimingStats& t, int width) {
  return cell(t.median_s * kUsPerS, width, 1) + cell(t.p95_s * kUsPerS, width, 1) +
         cell(t.max_s * kUsPerS, width, 1);
}

std::string format_agent_rows(const StructureTimes& t, const AgentTimingSummary& rti) {
  using Phase = TimingStats AgentTimingSummary::*;
  struct PhaseRow {
    const char* name;
    Phase phase;
    double paper_ms;
  };
  const control::PaperTableIIRow* paper = control::find_paper_table_ii(rti.agent);
  const std::array<PhaseRow, 3> phases{
      {{"preparation", &AgentTimingSummary::preparation, paper ? paper->preparation_ms : kNaN},
       {"feedback", &AgentTimingSummary::feedback, paper ? paper->feedback_ms : kNaN},
       {"overall", &AgentTimingSummary::overall, paper ? paper->overall_ms : kNaN}}};
  const AgentTimingSummary* ipopt = t.ipopt ? find_agent(*t.ipopt, rti.agent) : nullptr;
  std::string out;
  for (const PhaseRow& p : phases) {
    const TimingStats& r = rti.*p.phase;
    const bool has_ratio = ipopt != nullptr && p.phase != &AgentTimingSummary::preparation;
    out += left(control::to_string(rti.agent), 21) + left(p.name, 11) + stats_cells(r, 9);
    out += ipopt != nullptr ? stats_cells(ipopt->*p.phase, 10) : cell(kNaN, 30, 1);
    out += cell(has_ratio ? ratio((ipopt->*p.phase).median_s, r.median_s) : kNaN, 11, 1);
    out += cell(p.paper_ms, 10, 4) + cell(ratio(p.paper_ms * kSPerMs, r.median_s), 11, 1);
    out += "\n";
  }
  return out;
}

}  // namespace

std::string format_agents(const std::vector<StructureTimes>& all, const BenchArgs& args) {
  std::string out =
      "Per-agent time per sample over the lap, us, measured in this run\n"
      "  rti: one real-time iteration, --qp " +
      args.qp + ", " + std::to_string(args.agent_threads) +
      " agent thread(s); ipopt: solved to convergence (all of it counts as "
      "feedback)\n  ratios of the medians; paper: Table II (field test), ms\n";
  out += left("agent", 21) + left("phase", 11) +
         "  rti med      p95      max  ipopt med       p95       max  ipopt/rti  paper ms  "
         "paper/rti\n";
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) out += format_agent_rows(t, a);
  }
  return out;
}
namespace {}  // namespace

std::string format_walls(const std::vector<StructureTimes>& all) {
  std::string out =
      "Wall time of a whole sample (preparation_wall + feedback_wall), rti, us; agents one "
      "after the other (1 thread) or on two threads (ThreadPairRunner)\n";
  out += left("structure", 13) + left("agent threads", 13) +
         "samples     median        p95        max  median vs 1 thread\n";
  for (const StructureTimes& t : all) {
    std::vector<std::pair<int, const LapTimes*>> laps{{t.rti_threads, &t.rti}};
    if (t.rti_other) laps.emplace_back(3 - t.rti_threads, &*t.rti_other);
    std::sort(laps.begin(), laps.end());
    const double one_thread_s = laps.front().second->sample_wall.median_s;
    for (const auto& [threads, lap] : laps) {
      out += left(control::to_string(t.structure), 13) +
             left(std::to_string(threads) + (t.rti_other ? "" : " (one agent)"), 13) +
             cell(lap->samples, 7, 0) + stats_cells(lap->sample_wall, 11) +
             (threads == 2 ? cell(ratio(lap->sample_wall.median_s, one_thread_s), 19, 2) : "") +
             "\n";
    }
  }
  return out;
}
namespace {}  // namespace

std::string format_scaling(const std::vector<ScalingRow>& rows, const BenchArgs& args) {
  char head[200];
  std::snprintf(head, sizeof head,
                "Horizon scaling: centralized rti, %g lap per row (shorter than the runs above), "
                "medians, us\n",
                scaling_laps(args));
  std::string out = head;
  out += left("series", 8) + left("qp", 9) +
         "   N    Ts s  samples  failures  preparation  feedback   overall\n";
  for (const ScalingRow& r : rows) {
    out += left(r.series, 8) + left(control::to_string(r.qp), 9) + cell(r.horizon_steps, 4, 0) +
           cell(r.dt_s, 8, 3) + cell(r.samples, 9, 0) + cell(r.solver_failures, 10, 0) +
           cell(r.times.preparation.median_s * kUsPerS, 13, 1) +
           cell(r.times.feedback.median_s * kUsPerS, 10, 1) +
           cell(r.times.overall.median_s * kUsPerS, 10, 1) + "\n";
  }
  return out;
}
namespace {}  // namespace

std::string format_goals(const std::vector<Goal>& goals) {
  std::string out = "Timing goals:\n";
  int met = 0, measured = 0;
  for (const Goal& g : goals) {
    const char* op =
        g.kind == Goal::Kind::kAtMost ? "<=" : (g.kind == Goal::Kind::kAtLeast ? ">=" : ">");
    char buf[256];
    if (g.value) {
      std::snprintf(buf, sizeof buf, "  %s: %.1f %s %g: %s\n", g.text.c_str(), *g.value, op,
                    g.limit, *g.met() ? "met" : "NOT met");
      ++measured;
      met += *g.met() ? 1 : 0;
    } else {
      std::snprintf(buf, sizeof buf, "  %s %s %g: not measured in this run\n", g.text.c_str(), op,
                    g.limit);
    }
    out += buf;
  }
  out += "  met " + std::to_string(met) + " of " + std::to_string(measured) + " measured (" +
         std::to_string(goals.size()) + " goals)\n";
  return out;
}
namespace {

// ---------------------------------------------------------------------------------------------
// JSON

json stats_us(const TimingStats& t) {
  return {{"median", t.median_s * kUsPerS}, {"p95", t.p95_s * kUsPerS}, {"max", t.max_s * kUsPerS}};
}

json phases_us(const AgentTimingSummary& a) {
  return {{"preparation", stats_us(a.preparation)},
          {"feedback", stats_us(a.feedback)},
          {"overall", stats_us(a.overall)}};
}

json agent_json(const StructureTimes& t, const AgentTimingSummary& rti) {
  json j{{"structure", control::to_string(t.structure)},
         {"agent", control::to_string(rti.agent)},
         {"samples", rti.samples},
         {"solver_failures", t.rti.solver_failures},
         {"rti_us", phases_us(rti)},
         {"ipopt_us", nullptr},
         {"ipopt_over_rti", nullptr}};
  if (const AgentTimingSummary* ip = t.ipopt ? find_agent(*t.ipopt, rti.agent) : nullptr) {
    j["ipopt_us"] = phases_us(*ip);
    j["ipopt_over_rti"] = {{"feedback", ratio(ip->feedback.median_s, rti.feedback.median_s)},
                           {"overall", ratio(ip->overall.median_s, rti.overall.median_s)}};
  }
  if (const auto* p = control::find_paper_table_ii(rti.agent)) {
    j["paper_ms"] = {{"preparation", p->preparation_ms},
                     {"feedback", p->feedback_ms},
                     {"overall", p->overall_ms}};
    auto over = [](double paper_ms, double rti_s) { return ratio(paper_ms * kSPerMs, rti_s); };
    j["paper_over_rti"] = {{"preparation", over(p->preparation_ms, rti.preparation.median_s)},
                           {"feedback", over(p->feedback_ms, rti.feedback.median_s)},
                           {"overall", over(p->overall_ms, rti.overall.median_s)}};
  }
  return j;
}

json walls_json(const StructureTimes& t) {
  json rows = json::array();
  auto add = [&](int threads, const LapTimes& lap) {
    json r = stats_us(lap.sample_wall);
    r["structure"] = control::to_string(t.structure);
    r["agent_threads"] = threads;
    r["samples"] = lap.samples;
    rows.push_back(r);
  };
  add(t.rti_threads, t.rti);
  if (t.rti_other) add(3 - t.rti_threads, *t.rti_other);
  return rows;
}

json scaling_json(const std::vector<ScalingRow>& rows, const BenchArgs& args) {
  json out = {{"laps", scaling_laps(args)}, {"rows", json::array()}};
  for (const ScalingRow& r : rows) {
    out["rows"].push_back({{"series", r.series},
                           {"qp", control::to_string(r.qp)},
                           {"horizon_steps", r.horizon_steps},
                           {"dt_s", r.dt_s},
                           {"samples", r.samples},
                           {"solver_failures", r.solver_failures},
                           {"preparation_us", r.times.preparation.median_s * kUsPerS},
                           {"feedback_us", r.times.feedback.median_s * kUsPerS},
                           {"overall_us", r.times.overall.median_s * kUsPerS}});
  }
  return out;
}

json goals_json(const std::vector<Goal>& goals) {
  json out = json::array();
  for (const Goal& g : goals) {
    const std::optional<bool> met = g.met();
    out.push_back({{"goal", g.text},
                   {"value", g.value ? json(*g.value) : json(nullptr)},
                   {"limit", g.limit},
                   {"met", met ? json(*met) : json(nullptr)}});
  }
  return out;
}

}  // namespace

json bench_json(const BenchArgs& args, const std::vector<StructureTimes>& all,
                const std::optional<std::vector<ScalingRow>>& scaling,
                const std::vector<Goal>& goals, double load_before, double load_after) {
  json j{{"scenario", args.scenario},
         {"seed", args.seed},
         {"laps", args.laps},
         {"horizon_steps", args.horizon_steps},
         {"dt_s", args.dt_s},
         {"qp", args.qp},
         {"agent_threads", args.agent_threads},
         {"ipopt", !args.skip_ipopt},
         {"agents", json::array()},
         {"sample_wall_us", json::array()},
         {"scaling", scaling ? scaling_json(*scaling, args) : json(nullptr)},
         {"goals", goals_json(goals)},
         {"load_average", {{"before", load_before}, {"after", load_after}}}};
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) j["agents"].push_back(agent_json(t, a));
    for (const json& w : walls_json(t)) j["sample_wall_us"].push_back(w);
  }
  return j;
}
namespace {}  // namespace

}  // namespace hitch::app::bench_detail
