// scene: pointcloud_stream — a time-stamped sequence of point clouds (a YAML list of {t_s, file})
// inserted one after the other into one OctoMap octree with free-space ray casting from a sensor
// origin (occupied end points, free cells along each ray, so cells can also clear). A scene with
// the SceneUpdates feature: load() is the octree after the frames at t_s <= 0, update(t) inserts
// the frames whose time has come and returns the new scene. The octree travels as a .bt file
// (a snapshot per update, under the run's output folder or a private temporary folder).
#include <sstream>
#include <stdexcept>

#include <octomap/OcTree.h>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>
#include <recede/octomap/scene_params.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/registry.hpp>
#include <recede/scene_stream.hpp>

namespace {

namespace fs = std::filesystem;

struct Frame {
  double t_s = 0.0;
  fs::path file;
};

class PointCloudStream final : public recede::SceneSource, public recede::SceneUpdates {
 public:
  PointCloudStream(std::vector<Frame> frames, recede::collision::PointCloudOctreeOptions options,
                   fs::path output_dir, recede::Pose X_WO, std::string name)
      : frames_(std::move(frames)),
        options_(options),
        output_dir_(std::move(output_dir)),
        X_WO_(X_WO),
        name_(std::move(name)) {}

  recede::Scene load() override {
    tree_ = std::make_shared<octomap::OcTree>(options_.resolution_m);
    next_ = 0;
    snapshot_ = 0;
    // Frames at t <= 0 are the world at the start; a bad one is an input error (ConfigError).
    while (next_ < frames_.size() && frames_[next_].t_s <= 0.0) insert(frames_[next_++], true);
    return snapshot();
  }

  std::optional<recede::Scene> update(double t_s) override {
    if (!tree_) throw recede::TaskError("pointcloud_stream: update() before load()");
    bool changed = false;
    while (next_ < frames_.size() && frames_[next_].t_s <= t_s) {
      insert(frames_[next_++], false);
      changed = true;
    }
    if (!changed) return std::nullopt;
    return snapshot();
  }

 private:
  void insert(const Frame& f, bool before_run) {
    std::vector<Eigen::Vector3d> points;
    try {
      points = recede::collision::read_point_cloud(f.file);
    } catch (const recede::Error& e) {
      if (before_run) throw;
      std::ostringstream os;
      os << "pointcloud_stream: the frame at t = " << f.t_s << " s is unreadable: " << e.what();
      throw recede::TaskError(os.str());
    }
    try {
      recede::collision::insert_point_cloud(*tree_, points, options_);
    } catch (const std::invalid_argument& e) {
      std::ostringstream os;
      os << "pointcloud_stream: the frame at t = " << f.t_s << " s (" << f.file.string()
         << ") cannot be inserted: " << e.what();
      if (before_run) throw recede::ConfigError(os.str(), {f.file.string(), 0, 0});
      throw recede::TaskError(os.str());
    }
  }

  // Snapshots go where the Registry's OutputPolicy says (resolved once per load: the run's output
  // folder, or a new private temporary folder); a dry run writes none.
  recede::Scene snapshot() {
    if (snapshot_ == 0)
      dir_ = recede::collision::resolve_output(recede::Registry::instance().output_policy(),
                                               output_dir_, "octomap_stream",
                                               "recede_octomap_stream_");
    const int k = snapshot_++;
    recede::Obstacle o;
    o.name = name_;
    o.shape.type = recede::ShapeType::kOctree;
    if (!dir_.empty()) {
      const fs::path out = dir_ / (name_ + "_" + std::to_string(k) + ".bt");
      recede::collision::save_octree(*tree_, out);
      o.shape.file = fs::absolute(out).lexically_normal().string();
    }
    o.X_WO = X_WO_;
    return recede::Scene({o});
  }

  std::vector<Frame> frames_;
  recede::collision::PointCloudOctreeOptions options_;
  fs::path output_dir_;
  recede::Pose X_WO_;
  std::string name_;
  std::shared_ptr<octomap::OcTree> tree_;
  std::size_t next_ = 0;
  int snapshot_ = 0;
  fs::path dir_;  // where this load's snapshots go; empty in a dry run
};

struct PointCloudStreamOptions {
  fs::path frames;
  recede::collision::CloudOctreeParams octree;
  std::string output_dir;
  recede::collision::FramePoseParams pose;
  std::string name = "pointcloud_stream";
};

recede::ParamBinding<PointCloudStreamOptions> binding() {
  using O = PointCloudStreamOptions;
  return recede::ParamBinding<O>()
      .path("frames", &O::frames,
            "YAML list of {t_s, file}: point clouds (.ply/.xyz) with strictly increasing times "
            "[s] since the start of execution (the first at t_s = 0); files relative to the list",
            true)
      .nested(&O::octree, recede::collision::cloud_octree_binding())
      .string("output_dir", &O::output_dir,
              "folder for the octree snapshots, relative to the run's output folder (empty: "
              "octomap_stream/; without one, a private temporary folder); absolute only with "
              "--allow-absolute-output")
      .nested(&O::pose, recede::collision::frame_pose_binding("cloud frame"))
      .string("name", &O::name, "obstacle name (appears in distance results)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const PointCloudStreamOptions o = binding().bind(p);
  const fs::path& list = o.frames;
  if (!fs::exists(list)) p.fail("frames", "frame list '" + list.string() + "' does not exist");
  const recede::ConfigNode doc = recede::load_yaml_file(list);
  const recede::ConfigNode& seq = doc.has("frames") ? doc.at("frames") : doc;
  if (!seq.is_sequence() || seq.size() == 0)
    seq.fail("expected a non-empty list of {t_s, file} (or a map with 'frames:')");
  std::vector<Frame> frames;
  for (const auto& e : seq.elements()) {
    e.require_keys_in({"t_s", "file"}, "a frame");
    Frame f{e.at("t_s").as_double(), e.at("file").as_path()};
    if (frames.empty() && f.t_s != 0.0)
      e.at("t_s").fail("the first frame must be at t_s = 0 (the world at the start)");
    if (!frames.empty() && !(f.t_s > frames.back().t_s))
      e.at("t_s").fail("time stamps must be strictly increasing");
    if (!fs::exists(f.file))
      e.at("file").fail("point cloud '" + f.file.string() + "' does not exist");
    frames.push_back(std::move(f));
  }
  const recede::collision::PointCloudOctreeOptions octree =
      recede::collision::cloud_octree_options(o.octree, p);
  const recede::Pose X_WO = recede::collision::frame_pose(o.pose, p);
  return std::make_unique<PointCloudStream>(
      std::move(frames), octree,
      recede::collision::checked_output_param(p, "output_dir", o.output_dir, false), X_WO, o.name);
}

}  // namespace

RECEDE_PLUGIN(pointcloud_stream,
              (recede::PluginInfo{.kind = recede::Kind::kScene,
                                  .name = "pointcloud_stream",
                                  .version = "1.0.0",
                                  .description = "time-stamped point clouds -> OctoMap octree "
                                                 "updated during the run (ray-cast free space)",
                                  .properties = recede::Property::kOctree,
                                  .features = recede::features_of<PointCloudStream>(),
                                  .schema = &schema,
                                  .create = &create}))
