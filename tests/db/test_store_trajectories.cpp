// Trajectories: one id per name, versions per content, dedup of identical content, activation.

#include <gtest/gtest.h>

#include <string>

#include "db/store_test_support.hpp"
#include "hitch/db/sha256.hpp"
#include "hitch/db/store.hpp"

namespace hitch::db {
namespace {

using testing::TempDir;

const std::string kFirst = R"({"points":[[0,0],[10,0],[20,5]]})";
const std::string kSecond = R"({"points":[[0,0],[10,0],[20,6]]})";

TEST(StoreTrajectories, VersionsIncrementPerNameAndIdenticalContentIsNotStoredTwice) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const TrajectoryRecord a1 = store.put_trajectory("north field", "json", kFirst);
  EXPECT_EQ(a1.id, "traj-1");
  EXPECT_EQ(a1.version, 1);
  EXPECT_EQ(a1.name, "north field");
  EXPECT_EQ(a1.format, "json");
  EXPECT_EQ(a1.canonical_json, kFirst);
  EXPECT_EQ(a1.content_hash, sha256_hex(kFirst));
  EXPECT_EQ(a1.content_hash.size(), 64u);
  EXPECT_GT(a1.created_unix_ms, 1'600'000'000'000);
  EXPECT_FALSE(a1.active);

  const TrajectoryRecord again = store.put_trajectory("north field", "csv", kFirst);
  EXPECT_EQ(again.id, "traj-1");
  EXPECT_EQ(again.version, 1) << "identical content: the existing record";
  EXPECT_EQ(again.format, "json");
  EXPECT_EQ(again.created_unix_ms, a1.created_unix_ms);

  const TrajectoryRecord a2 = store.put_trajectory("north field", "geojson", kSecond);
  EXPECT_EQ(a2.id, "traj-1");
  EXPECT_EQ(a2.version, 2);
  EXPECT_EQ(a2.content_hash, sha256_hex(kSecond));
  EXPECT_EQ(store.put_trajectory("north field", "json", kFirst).version, 1) << "any version";

  const TrajectoryRecord b1 = store.put_trajectory("south field", "json", kFirst);
  EXPECT_EQ(b1.id, "traj-2") << "same content, other name: its own id";
  EXPECT_EQ(b1.version, 1);

  const std::vector<TrajectoryRecord> all = store.list_trajectories();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].id + "/" + std::to_string(all[0].version), "traj-1/1");
  EXPECT_EQ(all[1].id + "/" + std::to_string(all[1].version), "traj-1/2");
  EXPECT_EQ(all[2].id + "/" + std::to_string(all[2].version), "traj-2/1");
  for (const TrajectoryRecord& r : all) {
    EXPECT_TRUE(r.canonical_json.empty()) << "listing leaves the content out";
    EXPECT_FALSE(r.content_hash.empty());
  }

  EXPECT_EQ(store.get_trajectory("traj-1")->version, 2) << "latest";
  EXPECT_EQ(store.get_trajectory("traj-1", 1)->canonical_json, kFirst);
  EXPECT_EQ(store.get_trajectory("traj-1", 2)->canonical_json, kSecond);
  EXPECT_FALSE(store.get_trajectory("traj-1", 3));
  EXPECT_FALSE(store.get_trajectory("traj-9"));

  EXPECT_THROW(store.put_trajectory("", "json", kFirst), std::invalid_argument);
  EXPECT_THROW(store.put_trajectory("x", "", kFirst), std::invalid_argument);
  EXPECT_THROW(store.put_trajectory("x", "json", ""), std::invalid_argument);
}

TEST(StoreTrajectories, OneVersionIsActiveAndAnUnknownOneLeavesItInUse) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  {
    Store store = Store::open(file);
    EXPECT_FALSE(store.active_trajectory());
    store.put_trajectory("north field", "json", kFirst);
    store.put_trajectory("north field", "json", kSecond);
    store.put_trajectory("south field", "csv", kFirst);

    store.set_active_trajectory("traj-1");  // the latest version
    std::optional<TrajectoryRecord> active = store.active_trajectory();
    ASSERT_TRUE(active);
    EXPECT_EQ(active->id, "traj-1");
    EXPECT_EQ(active->version, 2);
    EXPECT_TRUE(active->active);
    EXPECT_EQ(active->canonical_json, kSecond);

    store.set_active_trajectory("traj-1", 1);
    EXPECT_EQ(store.active_trajectory()->version, 1);
    int flagged = 0;
    for (const TrajectoryRecord& r : store.list_trajectories()) {
      flagged += r.active;
      if (r.active) {
        EXPECT_EQ(r.version, 1);
      }
    }
    EXPECT_EQ(flagged, 1);
    EXPECT_TRUE(store.get_trajectory("traj-1", 1)->active);
    EXPECT_FALSE(store.get_trajectory("traj-1", 2)->active);

    for (auto [id, version] :
         {std::pair<const char*, std::optional<int>>{"traj-9", std::nullopt}, {"traj-1", 7}}) {
      try {
        store.set_active_trajectory(id, version);
        ADD_FAILURE() << id;
      } catch (const StoreError& e) {
        EXPECT_EQ(e.kind(), StoreErrorKind::kNotFound);
      }
    }
    EXPECT_EQ(store.active_trajectory()->id, "traj-1");
    EXPECT_EQ(store.active_trajectory()->version, 1);
    store.set_active_trajectory("traj-2");
  }
  Store reopened = Store::open(file);
  EXPECT_EQ(reopened.active_trajectory()->id, "traj-2") << "durable";
  EXPECT_EQ(reopened.put_trajectory("west field", "json", "{}").id, "traj-3");
}

}  // namespace
}  // namespace hitch::db
