// pointcloud_stream: frames inserted when their time comes, free-space ray casting clears cells,
// bad input before the run (ConfigError), a frame unreadable at its time (TaskError).
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/features.hpp>
#include <recede/octomap/octree_io.hpp>
#include <recede/registry.hpp>
#include <recede/scene_stream.hpp>

#include "stub_context.hpp"

namespace recede {
namespace {

namespace fs = std::filesystem;

using Ctx = testing::StubContext;

fs::path dir() {
  static const fs::path d = [] {
    const fs::path p =
        fs::temp_directory_path() / ("recede_pointcloud_stream_test_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

void write(const std::string& name, const std::string& text) {
  std::ofstream(dir() / name) << text;
}

PluginPtr<SceneSource> make(Ctx& ctx, const std::string& frames_yaml) {
  write("frames.yaml", frames_yaml);
  Registry::instance().scan({RECEDE_PLUGIN_DIR});
  EXPECT_TRUE(
      Registry::instance().find(Kind::kScene, "pointcloud_stream").has(Feature::kSceneUpdates));
  Registry::instance().set_output_policy({dir() / "out", false, false});
  return Registry::instance().create<SceneSource>(
      Kind::kScene, "pointcloud_stream",
      parse_yaml("{frames: " + (dir() / "frames.yaml").string() + ", resolution_m: 0.05}",
                 "<test>"),
      ctx);
}

std::size_t occupied(const Scene& s) {
  EXPECT_EQ(s.obstacles().size(), 1u);
  EXPECT_EQ(s.obstacles()[0].shape.type, ShapeType::kOctree);
  return collision::occupied_leaves(*collision::load_octree(s.obstacles()[0].shape.file), 0.5)
      .size();
}

bool occupied_near(const Scene& s, const Eigen::Vector3d& p) {
  for (const auto& l :
       collision::occupied_leaves(*collision::load_octree(s.obstacles()[0].shape.file), 0.5))
    if ((l.center - p).cwiseAbs().maxCoeff() <= 0.5 * l.size_m + 1e-4) return true;
  return false;
}

TEST(PointCloudStream, FramesArriveOnTimeAndRaysClearCells) {
  write("a.xyz", "0.575 0.025 0.275\n");  // cell centres at 5 cm resolution
  write("b.xyz", "0.575 0.325 0.275\n");
  write("far.xyz", "1.725 0.075 0.825\n");  // on the sensor ray through a.xyz's point, 3x as far
  Ctx ctx;
  auto src = make(ctx, R"(
frames:
  - {t_s: 0.0, file: a.xyz}
  - {t_s: 0.5, file: b.xyz}
  - {t_s: 1.0, file: far.xyz}
  - {t_s: 1.5, file: far.xyz}
  - {t_s: 2.0, file: far.xyz}
)");
  auto* stream = &require_feature<SceneUpdates>(*src, "pointcloud_stream");
  const Scene s0 = src->load();
  EXPECT_EQ(occupied(s0), 1u);
  EXPECT_TRUE(occupied_near(s0, {0.575, 0.025, 0.275}));
  EXPECT_FALSE(stream->update(0.1).has_value());  // nothing new yet
  const auto s1 = stream->update(0.5);
  ASSERT_TRUE(s1.has_value());
  EXPECT_TRUE(occupied_near(*s1, {0.575, 0.025, 0.275}));
  EXPECT_TRUE(occupied_near(*s1, {0.575, 0.325, 0.275}));
  EXPECT_FALSE(stream->update(0.7).has_value());
  // Three scans through the first point's cell (log-odds +0.85 for its hit, -0.41 per miss):
  // free-space updates clear it (incremental insertion into one octree, not a rebuild per frame).
  const auto s3 = stream->update(2.0);
  ASSERT_TRUE(s3.has_value());
  EXPECT_FALSE(occupied_near(*s3, {0.575, 0.025, 0.275}));
  EXPECT_TRUE(occupied_near(*s3, {1.725, 0.075, 0.825}));
  EXPECT_TRUE(occupied_near(*s3, {0.575, 0.325, 0.275}));
}

TEST(PointCloudStream, BadInputBeforeTheRunAndABrokenFrameDuringIt) {
  write("a.xyz", "0.6 0.0 0.3\n");
  write("broken.xyz", "0.6 zero 0.3\n");
  Ctx ctx;
  auto expect_config_error = [&](const std::string& yaml, const std::string& what) {
    try {
      (void)make(ctx, yaml);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("frames.yaml:"), std::string::npos) << e.what();
    }
  };
  expect_config_error("[{t_s: 0, file: a.xyz}, {t_s: 1, file: missing.xyz}]", "does not exist");
  expect_config_error("[{t_s: 0, file: a.xyz}, {t_s: 0, file: a.xyz}]", "strictly increasing");
  expect_config_error("[{t_s: 0.5, file: a.xyz}]", "t_s = 0");
  auto src = make(ctx, "[{t_s: 0, file: a.xyz}, {t_s: 1, file: broken.xyz}]");
  auto* stream = &require_feature<SceneUpdates>(*src, "pointcloud_stream");
  (void)src->load();
  EXPECT_FALSE(stream->update(0.5).has_value());
  try {
    (void)stream->update(1.0);
    ADD_FAILURE() << "a broken frame was accepted";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("t = 1 s is unreadable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("broken.xyz"), std::string::npos) << e.what();
  }
}

// Snapshots are written under the run's output folder, or a private temporary folder without
// one, never to an absolute or "../" path unless allowed, and not at all in a dry run.
TEST(PointCloudStream, SnapshotsStayUnderTheAllowedFolders) {
  write("a.xyz", "0.6 0.0 0.3\n");
  write("list.yaml", "[{t_s: 0, file: a.xyz}]");
  Ctx ctx;
  Registry& registry = Registry::instance();
  registry.scan({RECEDE_PLUGIN_DIR});
  auto create = [&](const std::string& extra) {
    return registry.create<SceneSource>(
        Kind::kScene, "pointcloud_stream",
        parse_yaml("{frames: " + (dir() / "list.yaml").string() + extra + "}", "<test>"), ctx);
  };
  auto snapshot_file = [&](const std::string& extra) {
    return fs::path(create(extra)->load().obstacles()[0].shape.file);
  };
  const fs::path out = dir() / "run_out";
  registry.set_output_policy({out, false, false});
  EXPECT_EQ(snapshot_file("").parent_path(), out / "octomap_stream");
  EXPECT_EQ(snapshot_file(", output_dir: sub").parent_path(), out / "sub");
  for (const std::string bad : {", output_dir: /tmp/anywhere", ", output_dir: ../up"})
    EXPECT_THROW((void)create(bad), ConfigError) << bad;

  registry.set_output_policy({{}, false, false});  // no output folder: a private one per load
  const fs::path a = snapshot_file(""), b = snapshot_file("");
  EXPECT_TRUE(fs::exists(a));
  EXPECT_NE(a.parent_path(), b.parent_path());
  EXPECT_EQ(fs::status(a.parent_path().parent_path()).permissions() & fs::perms::all,
            fs::perms::owner_all);
  fs::remove_all(a.parent_path().parent_path());
  fs::remove_all(b.parent_path().parent_path());

  registry.set_output_policy({{}, true, false});  // dry run
  EXPECT_TRUE(snapshot_file("").empty());
}

}  // namespace
}  // namespace recede
