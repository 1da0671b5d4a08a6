// A full disk while guidance is engaged: the store's writer degrades (drops and counts), the
// API raises the service fault "storage_degraded" in the status and in the live stream, the
// control loop keeps steering, and once space is back the store recovers and stays intact. The
// full disk is SQLite's page quota (max_page_count), which fails writes with SQLITE_FULL exactly
// as a full file system does (docs/store.md).
#include <gtest/gtest.h>

#include "api_fixture.hpp"
#include "hitch/db/store.hpp"
#include "hitch/db/store_writer.hpp"
#include "hitch/runtime/runtime.hpp"

namespace hitch::app::api_test {
namespace {

bool has_fault(const json& status, std::string_view name) {
  for (const auto& f : status["faults"]) {
    if (f == name) return true;
  }
  return false;
}

TEST(ApiStorage, AFullDiskRaisesStorageDegradedWhileControlContinuesAndRecovers) {
  {
    LiveService svc;
    ASSERT_TRUE(svc.wait_engaged());
    ASSERT_TRUE(svc.wait_samples(20));

    svc.service().store().set_max_page_count(1);  // no page beyond the current size
    json status;
    ASSERT_TRUE(poll_until(
        [&] {
          status = svc.get_json("/api/v1/status");
          return status["storage"]["degraded"] == true;
        },
        std::chrono::seconds(30)))
        << status.dump();
    EXPECT_TRUE(has_fault(status, "storage_degraded")) << status["faults"].dump();
    EXPECT_FALSE(has_fault(status["supervisor"], "storage_degraded"));  // not a vehicle fault
    EXPECT_EQ(status["supervisor"]["state"], "engaged");
    EXPECT_NE(status["storage"]["last_error"].get<std::string>(), "");

    // Control continues: samples keep coming and the loop stays engaged and steering.
    hitch::testing::http::WsClient ws(svc.port());
    ASSERT_TRUE(ws.open());
    bool stream_says_degraded = false;
    for (int i = 0; i < 40 && !stream_says_degraded; ++i) {
      const auto m = ws.read();
      ASSERT_TRUE(m.has_value());
      const json j = json::parse(*m, nullptr, false);
      if (j.value("type", "") != "telemetry") continue;
      EXPECT_EQ(j["state"], "engaged");
      EXPECT_TRUE(j["steering"].get<bool>());
      for (const auto& f : j["faults"])
        stream_says_degraded = stream_says_degraded || f == "storage_degraded";
    }
    EXPECT_TRUE(stream_says_degraded);
    ASSERT_TRUE(svc.wait_samples(30));
    EXPECT_GT(svc.service().store().stats().samples_dropped, 0U);
    EXPECT_EQ(svc.service().runtime().counters().telemetry_dropped, 0U);

    // Space again: the writer leaves degraded at its next retry (every 5 s) and the fault clears.
    svc.service().store().set_max_page_count(0);
    ASSERT_TRUE(poll_until(
        [&] {
          status = svc.get_json("/api/v1/status");
          return status["storage"]["degraded"] == false;
        },
        std::chrono::seconds(30)))
        << status.dump();
    EXPECT_FALSE(has_fault(status, "storage_degraded"));
    const std::int64_t written = status["storage"]["samples_written"].get<std::int64_t>();
    ASSERT_TRUE(poll_until(
        [&] {
          return svc.get_json("/api/v1/status")["storage"]["samples_written"].get<std::int64_t>() >
                 written + 5;
        },
        std::chrono::seconds(10)));
    EXPECT_EQ(svc.get_json("/api/v1/status")["supervisor"]["state"], "engaged");

    svc.service().stop();
    const db::Store store = db::Store::open_read_only(svc.data_dir() / "hitch.db");
    EXPECT_EQ(store.integrity_check(), "ok");
    const db::RunPage runs = store.list_runs({});
    ASSERT_EQ(runs.runs.size(), 1U);
    EXPECT_EQ(runs.runs[0].state, db::RunState::kEnded);  // its end was kept and written later
    EXPECT_GT(runs.runs[0].sample_count, 20);
  }
}

}  // namespace
}  // namespace hitch::app::api_test
