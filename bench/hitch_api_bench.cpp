// hitch_api_bench: the history queries of the HTTP API on a one-hour run (36,000 samples at
// 10 Hz), end to end: a store holding that run (and neighbours), the whole service in process on
// 127.0.0.1, and GET requests over a real socket. The run is left "running" when the file is
// written, so the service marks it aborted at start and its summary is computed from the
// stored samples (the expensive path; an ended run's summary is stored text).
//
//   hitch_api_bench [--queries N]
//
// Prints the median and max time per request (client side: request sent -> body received)
// and the body sizes. Reported in docs/benchmarks.md ("API history queries").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "beast_client.hpp"
#include "bench_samples.hpp"
#include "hitch/db/store.hpp"
#include "serve_config.hpp"
#include "service.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
  std::vector<double> ms;
  std::size_t bytes = 0;
  int status = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int queries = 15;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--queries") queries = std::max(1, std::atoi(argv[i + 1]));
  }
  char pattern[] = "/tmp/hitch-api-bench-XXXXXX";
  if (::mkdtemp(pattern) == nullptr) return 1;
  const std::filesystem::path dir = pattern;
  std::int64_t run = 0;
  {
    hitch::db::Store store = hitch::db::Store::open(dir / "hitch.db");
    for (int other = 0; other < 3; ++other) {
      const std::int64_t id = store.begin_run(hitch::bench::start());
      std::vector<hitch::db::SampleRow> rows;
      for (int i = 0; i < 36'000; ++i) rows.push_back(hitch::bench::sample(id, i));
      store.append_samples(rows);
      if (other == 1) run = id;
    }
  }
  hitch::app::ServeConfig config = hitch::app::default_serve_config();
  config.http_listen = "127.0.0.1:0";
  config.data_dir = dir.string();
  config.log_level = "warn";
  config.runtime.engage_at_start = false;  // no new run: the queries read the stored ones
  config.engage_at_start_set = true;
  hitch::app::Service service(config);
  service.start();
  const unsigned short port = service.http_port();

  const std::string base = "/api/v1/runs/" + std::to_string(run);
  const std::vector<std::pair<std::string, std::string>> targets = {
      {"samples, JSON, all", base + "/samples"},
      {"samples, CSV, all", base + "/samples?format=csv"},
      {"samples, JSON, every 10th", base + "/samples?every=10"},
      {"summary (computed from the samples)", base + "/summary"},
      {"run metadata", base},
      {"runs list", "/api/v1/runs?limit=100"},
  };
  std::vector<Timing> results(targets.size());
  for (int q = 0; q < queries; ++q) {
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const Clock::time_point t0 = Clock::now();
      const hitch::testing::http::Reply r =
          hitch::testing::http::request(port, "GET", targets[k].second);
      results[k].ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      results[k].bytes = r.body.size();
      results[k].status = r.status;
    }
  }
  service.stop();

  std::printf("hitch api bench: one-hour run (36,000 samples) of 3 in the store, %d queries each\n",
              queries);
  std::printf("%-40s %6s %10s %10s %12s\n", "GET", "status", "median ms", "max ms", "body bytes");
  for (std::size_t k = 0; k < targets.size(); ++k) {
    std::printf("%-40s %6d %10.1f %10.1f %12zu\n", targets[k].first.c_str(), results[k].status,
                median(results[k].ms),
                *std::max_element(results[k].ms.begin(), results[k].ms.end()), results[k].bytes);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
