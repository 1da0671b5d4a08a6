// hitch_stream_bench: does the live stream's load reach the control loop (docs/benchmarks.md,
// "Live stream load")? Not a test: timings on a shared machine are reported, not checked.
//
//   hitch_stream_bench [--seconds S] [--clients N] [--keep DIR]
//
// The whole service runs in process exactly as `hitch serve` wires it (hitch::app::Service:
// embedded virtual vehicle, control runtime, run store logging every sample, HTTP API on
// 127.0.0.1 port 0, temporary data folder). Once guidance has engaged (by itself, after ~1.2 s)
// two phases of S seconds (30) follow: no WebSocket client, then N clients (50) on
// /api/v1/stream, all on one Asio thread of this process, each reading every message as it
// arrives (10 Hz). The loop's lateness (sample started - scheduled) of every sample of a phase
// comes from the run store through GET /api/v1/runs/{id}/samples (the exact values), and, as a
// cross-check, from the difference of the /metrics histogram between the phase's start and end
// (coarse buckets: an upper bound of the quantile). Everything is read through the HTTP API; the
// service's internals are not touched.

// clang-format off
#include <utility>  // before Asio (Boost 1.74 with C++20)
// clang-format on

#include <spdlog/spdlog.h>
#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "serve_config.hpp"
#include "service.hpp"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace websocket = boost::beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

std::int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

/// GET http://127.0.0.1:port`target` (one connection per request); throws on a non-200 status.
std::string http_get(unsigned short port, const std::string& target) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(asio::ip::make_address_v4("127.0.0.1"), port));
  bhttp::request<bhttp::empty_body> req(bhttp::verb::get, target, 11);
  req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port));
  bhttp::write(socket, req);
  beast::flat_buffer buffer;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(std::uint64_t{1} << 30);
  bhttp::read(socket, buffer, parser);
  beast::error_code ignored;
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  if (parser.get().result_int() != 200) {
    throw std::runtime_error("GET " + target + ": HTTP " +
                             std::to_string(parser.get().result_int()) + " " +
                             parser.get().body().substr(0, 200));
  }
  return std::move(parser.get().body());
}

nlohmann::json get_json(unsigned short port, const std::string& target) {
  return nlohmann::json::parse(http_get(port, target));
}

/// The /metrics values this bench reads: the lateness histogram (cumulative counts by `le`) and
/// a few counters.
struct MetricsSnapshot {
  std::map<double, double> lateness_le;  ///< le (s, +Inf as infinity) -> cumulative count.
  double stream_dropped = 0.0;
  double stream_sent = 0.0;
};

MetricsSnapshot read_metrics(unsigned short port) {
  MetricsSnapshot m;
  std::istringstream in(http_get(port, "/metrics"));
  std::string line;
  const std::string bucket = "hitch_loop_lateness_seconds_bucket{le=\"";
  while (std::getline(in, line)) {
    if (line.rfind(bucket, 0) == 0) {
      const std::size_t close = line.find('"', bucket.size());
      const std::string le = line.substr(bucket.size(), close - bucket.size());
      const double bound = le == "+Inf" ? HUGE_VAL : std::stod(le);
      m.lateness_le[bound] = std::stod(line.substr(line.rfind(' ') + 1));
    } else if (line.rfind("hitch_stream_messages_dropped_total ", 0) == 0) {
      m.stream_dropped = std::stod(line.substr(line.rfind(' ') + 1));
    } else if (line.rfind("hitch_stream_messages_sent_total ", 0) == 0) {
      m.stream_sent = std::stod(line.substr(line.rfind(' ') + 1));
    }
  }
  return m;
}

/// The upper bound (ms) of the bucket holding the q-quantile of the samples observed between
/// two snapshots; "n/a" without samples, ">1000" in the overflow bucket.
std::string histogram_quantile_ms(const MetricsSnapshot& a, const MetricsSnapshot& b, double q) {
  const double total = b.lateness_le.rbegin()->second - a.lateness_le.rbegin()->second;
  if (total <= 0.0) return "n/a";
  for (const auto& [le, count] : b.lateness_le) {
    const auto before = a.lateness_le.find(le);
    const double delta = count - (before == a.lateness_le.end() ? 0.0 : before->second);
    if (delta >= q * total) {
      if (le == HUGE_VAL) return ">1000";
      char text[32];
      std::snprintf(text, sizeof text, "<=%g", le * 1e3);
      return text;
    }
  }
  return "n/a";
}

/// The status values compared between a phase's start and end.
struct StatusSnapshot {
  std::int64_t run_id = 0;
  std::int64_t samples_written = 0;
  std::int64_t telemetry_dropped = 0;
  std::int64_t loop_samples = 0;
  std::int64_t overruns = 0;
  std::int64_t stream_clients = 0;
  bool engaged = false;
};

StatusSnapshot read_status(unsigned short port) {
  const nlohmann::json s = get_json(port, "/api/v1/status");
  StatusSnapshot out;
  out.engaged = s.value("engaged", false);
  if (s.contains("run") && s["run"].is_object()) out.run_id = s["run"].value("id", std::int64_t{0});
  out.samples_written = s["storage"].value("samples_written", std::int64_t{0});
  out.telemetry_dropped = s["loop"].value("telemetry_dropped", std::int64_t{0});
  out.loop_samples = s["loop"].value("samples", std::int64_t{0});
  out.overruns = s["loop"].value("overruns", std::int64_t{0});
  out.stream_clients = s["stream"].value("clients", std::int64_t{0});
  return out;
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// One live stream client: counts telemetry messages, the `dropped` notices' counts, and the
/// delivery delay (receive time - the message's time_unix_ms) of each telemetry message.
struct StreamClient {
  explicit StreamClient(asio::io_context& ioc) : ws(ioc) {}
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buffer;
  std::atomic<std::uint64_t> telemetry{0};
  std::atomic<std::uint64_t> dropped_notified{0};
  std::atomic<bool> done{false};
  std::vector<double> delay_ms;  ///< Only touched by the Asio thread until it is joined.
};

std::int64_t json_int_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return -1;
  return std::strtoll(text.c_str() + at + key.size(), nullptr, 10);
}

void read_loop(StreamClient& c) {
  c.ws.async_read(c.buffer, [&c](beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) {  // closed (by close(), or by the server)
      c.done.store(true);
      return;
    }
    const std::string text = beast::buffers_to_string(c.buffer.data());
    c.buffer.consume(c.buffer.size());
    if (text.find("\"type\":\"telemetry\"") != std::string::npos) {
      c.telemetry.fetch_add(1);
      const std::int64_t sent_ms = json_int_after(text, "\"time_unix_ms\":");
      if (sent_ms > 0) c.delay_ms.push_back(static_cast<double>(unix_ms() - sent_ms));
    } else if (text.find("\"type\":\"dropped\"") != std::string::npos) {
      c.dropped_notified.fetch_add(static_cast<std::uint64_t>(json_int_after(text, "\"count\":")));
    }
    read_loop(c);
  });
}

/// N clients on one Asio thread. Connected (handshake done) by the constructor.
class StreamClients {
 public:
  StreamClients(unsigned short port, int n) {
    const std::string host = "127.0.0.1:" + std::to_string(port);
    for (int i = 0; i < n; ++i) {
      auto c = std::make_unique<StreamClient>(ioc_);
      c->ws.next_layer().connect(tcp::endpoint(asio::ip::make_address_v4("127.0.0.1"), port));
      c->ws.handshake(host, "/api/v1/stream");
      clients_.push_back(std::move(c));
    }
    for (auto& c : clients_) read_loop(*c);
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~StreamClients() { close(); }
  StreamClients(const StreamClients&) = delete;
  StreamClients& operator=(const StreamClients&) = delete;

  std::vector<std::uint64_t> telemetry_counts() const {
    std::vector<std::uint64_t> v;
    for (const auto& c : clients_) v.push_back(c->telemetry.load());
    return v;
  }
  std::uint64_t dropped_notified() const {
    std::uint64_t n = 0;
    for (const auto& c : clients_) n += c->dropped_notified.load();
    return n;
  }
  int closed_early() const {
    int n = 0;
    for (const auto& c : clients_) n += c->done.load() ? 1 : 0;
    return n;
  }
  /// Closes every connection (close handshake, 3 s at most), joins the thread.
  void close() {
    if (!thread_.joinable()) return;
    asio::post(ioc_, [this] {
      for (auto& c : clients_) {
        if (!c->done.load()) c->ws.async_close(websocket::close_code::normal, [](auto) {});
      }
    });
    const auto deadline = Clock::now() + std::chrono::seconds(3);
    while (Clock::now() < deadline &&
           std::any_of(clients_.begin(), clients_.end(), [](const auto& c) { return !c->done; })) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ioc_.stop();
    thread_.join();
  }
  /// Every telemetry message's delivery delay (after close()).
  std::vector<double> delays_ms() const {
    std::vector<double> all;
    for (const auto& c : clients_) all.insert(all.end(), c->delay_ms.begin(), c->delay_ms.end());
    std::sort(all.begin(), all.end());
    return all;
  }

 private:
  asio::io_context ioc_;
  std::vector<std::unique_ptr<StreamClient>> clients_;
  std::thread thread_;
};

struct PhaseResult {
  std::string name;
  std::size_t samples = 0;
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::string hist_p50, hist_p99;
  std::string msgs_min = "-", msgs_median = "-";
  std::string delay = "-";
  std::int64_t dropped = 0;
  std::int64_t store_written = 0;
  std::int64_t telemetry_dropped = 0;
  std::int64_t overruns = 0;
  std::string load_start, load_end;
  std::string note;
};

/// Runs one phase of `seconds` with `clients` stream clients (connected before it begins).
PhaseResult run_phase(unsigned short port, const std::string& name, double seconds, int clients) {
  PhaseResult r;
  r.name = name;
  std::unique_ptr<StreamClients> stream;
  if (clients > 0) {
    stream = std::make_unique<StreamClients>(port, clients);
    // Every client has its hello and a first telemetry message before the phase begins.
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < deadline) {
      const auto counts = stream->telemetry_counts();
      if (*std::min_element(counts.begin(), counts.end()) > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  r.load_start = loadavg();
  const StatusSnapshot s0 = read_status(port);
  const MetricsSnapshot m0 = read_metrics(port);
  const std::vector<std::uint64_t> c0 =
      stream ? stream->telemetry_counts() : std::vector<std::uint64_t>{};
  const std::uint64_t n0 = stream ? stream->dropped_notified() : 0;
  const std::int64_t t0_ms = unix_ms();

  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));

  const std::int64_t t1_ms = unix_ms();
  const std::vector<std::uint64_t> c1 =
      stream ? stream->telemetry_counts() : std::vector<std::uint64_t>{};
  const std::uint64_t n1 = stream ? stream->dropped_notified() : 0;
  const MetricsSnapshot m1 = read_metrics(port);
  const StatusSnapshot s1 = read_status(port);
  r.load_end = loadavg();
  if (stream) {
    if (const int early = stream->closed_early(); early > 0) {
      r.note += std::to_string(early) + " client(s) closed early; ";
    }
    stream->close();
    const std::vector<double> delays = stream->delays_ms();
    if (!delays.empty()) {
      char text[64];
      std::snprintf(text, sizeof text, "%.0f/%.0f", quantile(delays, 0.5), delays.back());
      r.delay = text;
    }
  }

  // The exact lateness of every sample of the phase, from the run store (committed every
  // 200 ms: wait for the last batch).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  if (s0.run_id != s1.run_id) r.note += "the run changed during the phase; ";
  const std::int64_t run_id = s1.run_id != 0 ? s1.run_id : s0.run_id;
  if (run_id != 0) {
    const nlohmann::json run = get_json(port, "/api/v1/runs/" + std::to_string(run_id));
    const double started_ms = run.value("started_unix_ms", 0.0);
    char target[160];
    std::snprintf(target, sizeof target,
                  "/api/v1/runs/%lld/samples?format=json&from_s=%.3f&to_s=%.3f",
                  static_cast<long long>(run_id),
                  std::max(0.0, (static_cast<double>(t0_ms) - started_ms) * 1e-3),
                  (static_cast<double>(t1_ms) - started_ms) * 1e-3);
    const nlohmann::json rows = get_json(port, target);
    const auto& columns = rows["columns"];
    std::size_t lateness_col = columns.size();
    std::size_t wall_col = columns.size();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == "lateness_s") lateness_col = i;
      if (columns[i] == "wall_unix_ms") wall_col = i;
    }
    if (lateness_col == columns.size()) throw std::runtime_error("no lateness_s column");
    std::vector<double> lateness_ms;
    for (const auto& row : rows["rows"]) {
      if (wall_col < columns.size() && row[wall_col].is_number()) {
        const auto wall = row[wall_col].get<std::int64_t>();
        if (wall < t0_ms || wall > t1_ms) continue;
      }
      if (row[lateness_col].is_number())
        lateness_ms.push_back(row[lateness_col].get<double>() * 1e3);
    }
    std::sort(lateness_ms.begin(), lateness_ms.end());
    r.samples = lateness_ms.size();
    if (!lateness_ms.empty()) {
      r.p50_ms = quantile(lateness_ms, 0.5);
      r.p99_ms = quantile(lateness_ms, 0.99);
      r.max_ms = lateness_ms.back();
    }
  } else {
    r.note += "no run (not engaged); ";
  }
  r.hist_p50 = histogram_quantile_ms(m0, m1, 0.5);
  r.hist_p99 = histogram_quantile_ms(m0, m1, 0.99);
  if (!c0.empty()) {
    std::vector<std::uint64_t> per_client;
    for (std::size_t i = 0; i < c0.size(); ++i) per_client.push_back(c1[i] - c0[i]);
    std::sort(per_client.begin(), per_client.end());
    r.msgs_min = std::to_string(per_client.front());
    r.msgs_median = std::to_string(per_client[per_client.size() / 2]);
  }
  r.dropped = static_cast<std::int64_t>(m1.stream_dropped - m0.stream_dropped);
  if (n1 != n0) r.note += "clients were told of " + std::to_string(n1 - n0) + " dropped; ";
  r.store_written = s1.samples_written - s0.samples_written;
  r.telemetry_dropped = s1.telemetry_dropped - s0.telemetry_dropped;
  r.overruns = s1.overruns - s0.overruns;
  return r;
}

int usage(const char* argv0) {
  std::fprintf(stderr, "usage: %s [--seconds S] [--clients N] [--keep DIR]\n", argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30.0;
  int clients = 50;
  std::string keep;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--clients" && i + 1 < argc) {
      clients = std::atoi(argv[++i]);
    } else if (a == "--keep" && i + 1 < argc) {
      keep = argv[++i];
    } else {
      return usage(argv[0]);
    }
  }
  if (!(seconds > 0.0) || clients < 1) return usage(argv[0]);

  spdlog::set_level(spdlog::level::warn);  // the service's log: warnings only
  std::filesystem::path dir;
  if (keep.empty()) {
    std::string templ =
        (std::filesystem::temp_directory_path() / "hitch_stream_bench_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      std::perror("mkdtemp");
      return 1;
    }
    dir = templ;
  } else {
    dir = keep;
    std::filesystem::remove_all(dir);
  }

  int rc = 0;
  try {
    hitch::app::ServeConfig config = hitch::app::default_serve_config();
    config.http_listen = "127.0.0.1:0";
    config.data_dir = dir.string();
    hitch::app::Service service(config);
    service.start();
    const unsigned short port = service.http_port();
    std::printf(
        "hitch_stream_bench: service on 127.0.0.1:%u, data %s; %g s per phase, %d clients\n", port,
        dir.c_str(), seconds, clients);
    std::printf("load average at start: %s; %u hardware threads\n", loadavg().c_str(),
                std::thread::hardware_concurrency());
    std::fflush(stdout);

    const auto deadline = Clock::now() + std::chrono::seconds(60);
    StatusSnapshot s = read_status(port);
    while (!s.engaged && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      s = read_status(port);
    }
    if (!s.engaged) throw std::runtime_error("guidance did not engage within 60 s");
    std::this_thread::sleep_for(std::chrono::seconds(1));  // past the engagement transient

    std::vector<PhaseResult> results;
    results.push_back(run_phase(port, "0 clients", seconds, 0));
    results.push_back(run_phase(port, std::to_string(clients) + " clients", seconds, clients));
    service.stop();

    std::printf(
        "\n| phase | samples | lateness p50 / p99 / max, ms | /metrics p50 / p99, ms | "
        "msgs per client min / median | delivery delay p50 / max, ms | dropped | "
        "store samples | telemetry dropped | overruns | load avg start -> end |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const PhaseResult& r : results) {
      std::printf(
          "| %s | %zu | %.3f / %.3f / %.3f | %s / %s | %s / %s | %s | %lld | %lld | %lld | "
          "%lld | %s -> %s |\n",
          r.name.c_str(), r.samples, r.p50_ms, r.p99_ms, r.max_ms, r.hist_p50.c_str(),
          r.hist_p99.c_str(), r.msgs_min.c_str(), r.msgs_median.c_str(), r.delay.c_str(),
          static_cast<long long>(r.dropped), static_cast<long long>(r.store_written),
          static_cast<long long>(r.telemetry_dropped), static_cast<long long>(r.overruns),
          r.load_start.c_str(), r.load_end.c_str());
    }
    for (const PhaseResult& r : results) {
      if (!r.note.empty()) std::printf("note (%s): %s\n", r.name.c_str(), r.note.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitch_stream_bench: %s\n", e.what());
    rc = 1;
  }
  if (keep.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  return rc;
}
