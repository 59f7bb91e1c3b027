// Deliberately broken collision backends:
//   broken_blind     never reports a collision (a missed collision is a safety defect)
//   broken_segfault  dereferences a null pointer in in_collision()
//   broken_always    reports a collision for every configuration (safe, but useless: a planner
//                    finds nothing, and "conservative" would hide it)
#include <recede/collision.hpp>
#include <recede/plugin_export.hpp>

namespace {

class Blind final : public recede::CollisionChecker {
 public:
  std::unique_ptr<recede::CollisionChecker> clone() const override {
    return std::make_unique<Blind>();
  }
  std::string body_name(int) const override { return "?"; }

 private:
  bool do_in_collision(const recede::JointVector&) override { return false; }
  recede::DistanceResult do_distance(const recede::JointVector&) override { return {1.0, -1, -1}; }
};

class Segfault final : public recede::CollisionChecker {
 public:
  std::unique_ptr<recede::CollisionChecker> clone() const override {
    return std::make_unique<Segfault>();
  }
  std::string body_name(int) const override { return "?"; }

 private:
  bool do_in_collision(const recede::JointVector& q) override {
    volatile int* null = nullptr;
    *null = static_cast<int>(q.size());  // SIGSEGV, deliberately
    return false;
  }
  recede::DistanceResult do_distance(const recede::JointVector&) override { return {1.0, -1, -1}; }
};

class Always final : public recede::CollisionChecker {
 public:
  std::unique_ptr<recede::CollisionChecker> clone() const override {
    return std::make_unique<Always>();
  }
  std::string body_name(int) const override { return "?"; }

 private:
  bool do_in_collision(const recede::JointVector&) override { return true; }
  recede::DistanceResult do_distance(const recede::JointVector&) override { return {0.0, -1, -1}; }
};

recede::ParamSchema no_params() { return {}; }
std::unique_ptr<recede::PluginObject> make_blind(const recede::Params&, recede::Context&) {
  return std::make_unique<Blind>();
}
std::unique_ptr<recede::PluginObject> make_always(const recede::Params&, recede::Context&) {
  return std::make_unique<Always>();
}
std::unique_ptr<recede::PluginObject> make_segfault(const recede::Params&, recede::Context&) {
  return std::make_unique<Segfault>();
}

}  // namespace

RECEDE_PLUGIN(broken_blind, (recede::PluginInfo{.kind = recede::Kind::kCollision,
                                                .name = "broken_blind",
                                                .version = "0.0.1",
                                                .description = "BROKEN: never reports a collision",
                                                .schema = &no_params,
                                                .create = &make_blind}))
RECEDE_PLUGIN(broken_segfault,
              (recede::PluginInfo{.kind = recede::Kind::kCollision,
                                  .name = "broken_segfault",
                                  .version = "0.0.1",
                                  .description = "BROKEN: segfaults in in_collision()",
                                  .schema = &no_params,
                                  .create = &make_segfault}))
RECEDE_PLUGIN(broken_always,
              (recede::PluginInfo{.kind = recede::Kind::kCollision,
                                  .name = "broken_always",
                                  .version = "0.0.1",
                                  .description = "BROKEN: reports a collision everywhere",
                                  .schema = &no_params,
                                  .create = &make_always}))
