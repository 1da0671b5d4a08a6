// Helper of StoreCrash (test_store_crash.cpp): opens a StoreWriter on argv[1], begins a run and
// submits samples continuously (4000/s) until killed, printing "committed <n>" (flushed at
// once) each time the writer's committed sample count changes. Never ends on its own.

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "db/store_test_support.hpp"
#include "hitch/db/store_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DB_FILE BATCH_INTERVAL_MS\n", argv[0]);
    return 2;
  }
  hitch::db::StoreOptions options;
  options.batch_interval_ms = std::stoi(argv[2]);
  options.batch_max = 1000;
  hitch::db::StoreWriter writer(argv[1], options);
  const std::int64_t run = writer.begin_run(hitch::db::testing::make_start());
  std::printf("run %lld\n", static_cast<long long>(run));
  std::fflush(stdout);
  std::uint64_t printed = 0;
  for (std::int64_t i = 0;; ++i) {
    writer.submit(hitch::db::testing::make_sample(run, i));
    if (i % 20 == 19) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const std::uint64_t committed = writer.stats().samples_written;
    if (committed != printed) {
      std::printf("committed %llu\n", static_cast<unsigned long long>(committed));
      std::fflush(stdout);
      printed = committed;
    }
  }
}
