// hitch_store_bench: the run store's sustained insert rate and its one-hour query
// (docs/store.md). Not a test: timings on a shared machine are reported as medians.
//
//   hitch_store_bench [--dir DIR] [--runs N] [--samples N] [--queries N]
//
// Insert: N runs (5) of M samples (200,000) each into a fresh file, through a StoreWriter
// (default options: a transaction per 200 ms or per 2000 rows; the producer re-submits when the
// bounded queue is full) and through Store::append_samples directly (2000 rows per call).
// Query: a run of 36,000 samples (one hour at 10 Hz), read whole and decimated by 10, Q times (20).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bench_samples.hpp"
#include "hitch/db/store.hpp"
#include "hitch/db/store_writer.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using hitch::bench::sample;
using hitch::bench::start;
using hitch::db::SampleRow;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct WriterRun {
  double rate_per_s = 0.0;
  std::uint64_t batches = 0;
  std::uint64_t rejected = 0;  // submissions refused by the full queue (re-submitted)
};

WriterRun insert_through_writer(const std::filesystem::path& file, int samples) {
  hitch::db::StoreWriter writer(file, hitch::db::StoreOptions{});
  writer.begin_run(start());
  writer.flush();
  const Clock::time_point t0 = Clock::now();
  for (std::int64_t i = 0; i < samples; ++i) {
    const SampleRow row = sample(0, i);
    while (!writer.submit(row)) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  writer.flush(std::chrono::minutes(5));
  WriterRun r;
  r.rate_per_s = samples / seconds_since(t0);
  const hitch::db::WriterStats s = writer.stats();
  r.batches = s.batches;
  r.rejected = s.samples_dropped;
  if (s.samples_written != static_cast<std::uint64_t>(samples)) {
    std::fprintf(stderr, "writer wrote %llu of %d samples\n",
                 static_cast<unsigned long long>(s.samples_written), samples);
    std::exit(1);
  }
  return r;
}

double insert_directly(const std::filesystem::path& file, int samples, int batch) {
  hitch::db::Store store = hitch::db::Store::open(file);
  const std::int64_t run = store.begin_run(start());
  std::vector<SampleRow> rows(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) rows[static_cast<std::size_t>(i)] = sample(run, i);
  const Clock::time_point t0 = Clock::now();
  for (int k = 0; k < samples; k += batch) {
    store.append_samples(std::span(rows).subspan(
        static_cast<std::size_t>(k), static_cast<std::size_t>(std::min(batch, samples - k))));
  }
  return samples / seconds_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "hitch_store_bench";
  int runs = 5, samples = 200'000, queries = 20;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--dir")
      dir = argv[i + 1];
    else if (flag == "--runs")
      runs = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--samples")
      samples = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--queries")
      queries = std::max(1, std::atoi(argv[i + 1]));
  }
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string command = argv[0];
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];

  std::vector<double> writer_rates, direct_rates;
  std::uint64_t batches = 0, rejected = 0;
  std::uintmax_t bytes = 0;
  for (int r = 0; r < runs; ++r) {
    const auto w = dir / ("writer" + std::to_string(r) + ".sqlite");
    const WriterRun wr = insert_through_writer(w, samples);
    writer_rates.push_back(wr.rate_per_s);
    batches += wr.batches;
    rejected += wr.rejected;
    const auto d = dir / ("direct" + std::to_string(r) + ".sqlite");
    direct_rates.push_back(insert_directly(d, samples, 2000));
    bytes = hitch::db::Store::open_read_only(d).file_size_bytes();
  }

  // One hour at 10 Hz, in a file that also holds the insert runs' neighbours.
  const auto qfile = dir / "query.sqlite";
  std::int64_t run = 0;
  {
    hitch::db::Store store = hitch::db::Store::open(qfile);
    for (int other = 0; other < 3; ++other) {  // runs before and after the one we query
      const std::int64_t id = store.begin_run(start());
      std::vector<SampleRow> rows;
      for (int i = 0; i < 36'000; ++i) rows.push_back(sample(id, i));
      store.append_samples(rows);
      if (other == 1) run = id;
    }
  }
  hitch::db::Store reader = hitch::db::Store::open_read_only(qfile);
  std::vector<double> full_ms, decimated_ms, run_ms;
  std::size_t full_rows = 0, decimated_rows = 0;
  for (int q = 0; q < queries; ++q) {
    Clock::time_point t0 = Clock::now();
    full_rows = reader.samples(run, 0.0, 1e9).size();
    full_ms.push_back(1e3 * seconds_since(t0));
    t0 = Clock::now();
    decimated_rows = reader.samples(run, 0.0, 1e9, 10).size();
    decimated_ms.push_back(1e3 * seconds_since(t0));
    t0 = Clock::now();
    (void)reader.get_run(run);
    run_ms.push_back(1e3 * seconds_since(t0));
  }

  std::printf("hitch store bench: %s\n", command.c_str());
  std::printf("folder %s, SQLite WAL, synchronous=NORMAL for batches\n\n", dir.string().c_str());
  std::printf("%-52s %14s\n", "measure", "median");
  std::printf(
      "%-52s %11.0f /s\n",
      ("insert via StoreWriter (" + std::to_string(runs) + " x " + std::to_string(samples) + ")")
          .c_str(),
      median(writer_rates));
  std::printf("%-52s %11.0f /s\n", "insert via append_samples, 2000 per transaction",
              median(direct_rates));
  std::printf("%-52s %11.2f ms\n",
              ("query 1 h run, all " + std::to_string(full_rows) + " rows").c_str(),
              median(full_ms));
  std::printf(
      "%-52s %11.2f ms\n",
      ("query 1 h run, decimated by 10 (" + std::to_string(decimated_rows) + " rows)").c_str(),
      median(decimated_ms));
  std::printf("%-52s %11.3f ms\n", "get_run (metadata and counters)", median(run_ms));
  std::printf("\nwriter: %.1f batches per run; producer re-submissions (queue full): %llu\n",
              static_cast<double>(batches) / runs, static_cast<unsigned long long>(rejected));
  std::printf("file: %.0f bytes per sample (%ju bytes for %d samples)\n",
              static_cast<double>(bytes) / samples, bytes, samples);
  std::printf("writer rates: ");
  for (double r : writer_rates) std::printf("%.0f ", r);
  std::printf("\ndirect rates: ");
  for (double r : direct_rates) std::printf("%.0f ", r);
  std::printf("\n");
  std::filesystem::remove_all(dir);
  return 0;
}
