#pragma once
// Collision cases: agreement with the reference `fcl` backend on random configurations in each
// reference scene. A configuration FCL finds in collision that the plugin calls free is a FAIL
// (missed collision: a safety defect); the reverse (conservative) is counted, and fails only when
// it is not conservatism: more than max_false_collision_share of the configurations FCL finds
// free by more than wide_margin_m, or a named state of the robot that FCL finds that free.
// Distance sign, concurrent queries ("thread_safe" only) and clone() independence.
#include <atomic>
#include <random>
#include <thread>

#include <recede/conformance/common_suite.hpp>

namespace recede::conformance {

/// Collisions the subject reports where the reference finds the robot free, with an obstacle
/// clearance above wide_margin_m. Left out of the margin: self-clearance (some of the Panda's
/// checked link pairs are always within a few cm of each other) and the support surface the base
/// stands on (about 1 cm below it).
struct FalseCollisions {
  int wide_free = 0;  ///< configurations with reference clearance > wide_margin_m
  int reported = 0;   ///< of those, the subject calls in collision
  std::string first;
};

/// The robot's named states (SRDF) that the reference finds free by a wide margin but the
/// subject calls in collision ("" when none).
inline std::string false_named_states(Harness& h, CollisionChecker& reference,
                                      CollisionChecker& obstacles, CollisionChecker& subject) {
  std::string out;
  for (const auto& [name, q] : h.robot().named_states()) {
    if (q.size() != h.dof() || reference.in_collision(q)) continue;
    if (obstacles.distance(q).distance_m > h.options().wide_margin_m && subject.in_collision(q))
      out += (out.empty() ? "'" : ", '") + name + "'";
  }
  return out;
}

inline CaseResult collision_agreement(Harness& h, SceneId id) {
  const Scene scene = reference_scene(id);
  auto reference = h.reference_checker(scene);
  auto obstacles = h.reference_obstacle_checker(scene);
  auto subject = h.make<CollisionChecker>(h.default_params(), scene);
  const auto qs =
      h.random_configurations(h.options().configurations_per_scene, 1000 + static_cast<int>(id));
  int missed = 0, conservative = 0, colliding = 0;
  std::string first_missed;
  FalseCollisions wide;
  for (const auto& q : qs) {
    const bool ref = reference->in_collision(q);
    const bool got = subject->in_collision(q);
    colliding += ref ? 1 : 0;
    if (ref && !got) {
      if (missed++ == 0) first_missed = str(q);
    }
    if (ref) continue;
    conservative += got ? 1 : 0;
    if (!(obstacles->distance(q).distance_m > h.options().wide_margin_m)) continue;
    ++wide.wide_free;
    if (got && wide.reported++ == 0) wide.first = str(q);
  }
  const std::string counts = std::to_string(qs.size()) + " configurations, " +
                             std::to_string(colliding) + " in collision (fcl), " +
                             std::to_string(conservative) + " conservative";
  if (missed > 0)
    return fail("missed " + std::to_string(missed) + " collisions in scene '" + to_string(id) +
                "' (" + counts + "); first at " + first_missed);
  const std::string margin = std::to_string(static_cast<int>(h.options().wide_margin_m * 100));
  if (wide.reported > h.options().max_false_collision_share * wide.wide_free)
    return fail("reports a collision at " + std::to_string(wide.reported) + " of " +
                std::to_string(wide.wide_free) + " configurations that fcl finds free by > " +
                margin + " cm in scene '" + to_string(id) + "' (at most " +
                std::to_string(static_cast<int>(h.options().max_false_collision_share * 100)) +
                " % allowed); first at " + wide.first);
  const std::string named = false_named_states(h, *reference, *obstacles, *subject);
  if (!named.empty())
    return fail("reports a collision at the named state(s) " + named +
                " that fcl finds free by > " + margin + " cm in scene '" + to_string(id) + "'");
  return pass(counts + "; " + std::to_string(wide.reported) + " of " +
              std::to_string(wide.wide_free) + " free by > " + margin + " cm reported colliding");
}
inline CaseResult case_collision_empty(Harness& h) {
  return collision_agreement(h, SceneId::kEmpty);
}
inline CaseResult case_collision_boxes(Harness& h) {
  return collision_agreement(h, SceneId::kBoxes);
}
inline CaseResult case_collision_shelf(Harness& h) {
  return collision_agreement(h, SceneId::kShelf);
}

/// distance() <= 0 where the plugin reports a collision, >= 0 where it reports free; and <= 0
/// where the reference reports a collision.
inline CaseResult case_collision_distance_sign(Harness& h) {
  const Scene scene = reference_scene(SceneId::kBoxes);
  auto reference = h.reference_checker(scene);
  auto subject = h.make<CollisionChecker>(h.default_params(), scene);
  const auto qs = h.random_configurations(h.options().distance_configurations, 77);
  for (const auto& q : qs) {
    const bool got = subject->in_collision(q);
    const double d = subject->distance(q).distance_m;
    if (std::isnan(d)) return fail("distance is NaN at " + str(q));
    if (got && d > 1e-6)
      return fail("in collision but distance " + std::to_string(d) + " m at " + str(q));
    if (!got && d < -1e-9)
      return fail("free but distance " + std::to_string(d) + " m at " + str(q));
    if (reference->in_collision(q) && d > 1e-6)
      return fail("fcl finds a collision but the distance is " + std::to_string(d) + " m at " +
                  str(q));
  }
  return pass(std::to_string(qs.size()) + " configurations");
}

/// Concurrent in_collision() calls on one object from 4 threads agree with a serial run.
inline CaseResult case_collision_thread_safe(Harness& h) {
  if (!h.subject().has(Property::kThreadSafe))
    return skip("no 'thread_safe' property (clone per thread)");
  const Scene scene = reference_scene(SceneId::kShelf);
  auto subject = h.make<CollisionChecker>(h.default_params(), scene);
  const auto qs = h.random_configurations(800, 99);
  std::vector<char> serial(qs.size()), parallel(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) serial[i] = subject->in_collision(qs[i]);
  std::vector<std::thread> threads;
  std::atomic<int> errors{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      try {
        for (std::size_t i = static_cast<std::size_t>(t); i < qs.size() * 4; i += 4) {
          const std::size_t k = i % qs.size();
          const char v = subject->in_collision(qs[k]);
          if (v != serial[k]) ++errors;
        }
      } catch (...) {
        ++errors;
      }
    });
  for (auto& th : threads) th.join();
  if (errors > 0)
    return fail(std::to_string(errors.load()) + " concurrent answers differ from the serial ones");
  return pass("4 threads x " + std::to_string(qs.size()) + " queries agree");
}

/// clone() gives an independent checker that agrees with the original (and outlives it).
inline CaseResult case_collision_clone(Harness& h) {
  const Scene scene = reference_scene(SceneId::kBoxes);
  auto subject = h.make<CollisionChecker>(h.default_params(), scene);
  std::unique_ptr<CollisionChecker> raw = subject->clone();
  if (!raw) return fail("clone() returned null");
  PluginPtr<CollisionChecker> copy = subject.adopt(std::move(raw));
  const auto qs = h.random_configurations(500, 123);
  std::vector<char> original(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) original[i] = subject->in_collision(qs[i]);
  subject = PluginPtr<CollisionChecker>();  // the clone must not depend on the original
  for (std::size_t i = 0; i < qs.size(); ++i)
    if (copy->in_collision(qs[i]) != original[i]) return fail("clone disagrees at " + str(qs[i]));
  return pass("clone agrees on " + std::to_string(qs.size()) +
              " configurations after the original is gone");
}

/// The MovingObstacles feature: after set_obstacle_poses() the plugin agrees with a reference
/// `fcl` built on a scene with the obstacles at those poses (no missed collision), and a clone made
/// afterwards sees the moved obstacles (its clones implement the feature too).
inline CaseResult case_collision_moving_obstacles(Harness& h) {
  const Scene scene = reference_scene(SceneId::kBoxes);
  auto subject = h.make<CollisionChecker>(h.default_params(), scene);
  MovingObstacles* const mover = feature<MovingObstacles>(*subject);
  if (mover == nullptr) return skip("no 'moving_obstacles' feature");
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> off(-0.25, 0.25);
  int checked = 0, colliding = 0;
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<Obstacle> moved = scene.obstacles();
    std::vector<Pose> poses;
    for (auto& o : moved) {
      o.X_WO.p += Eigen::Vector3d(off(rng), off(rng), off(rng));
      poses.push_back(o.X_WO);
    }
    mover->set_obstacle_poses(poses);
    auto reference = h.reference_checker(Scene(moved));
    std::unique_ptr<CollisionChecker> later_clone = subject->clone();
    if (feature<MovingObstacles>(*later_clone) == nullptr)
      return fail("a clone does not implement the 'moving_obstacles' feature");
    const auto qs = h.random_configurations(400, 500 + trial);
    for (const auto& q : qs) {
      const bool ref = reference->in_collision(q);
      colliding += ref ? 1 : 0;
      ++checked;
      if (ref && !subject->in_collision(q))
        return fail("missed a collision after set_obstacle_poses (trial " + std::to_string(trial) +
                    ") at " + str(q));
      if (ref && !later_clone->in_collision(q))
        return fail("a clone made after set_obstacle_poses misses a collision at " + str(q));
    }
  }
  return pass(std::to_string(checked) + " configurations over 4 moved scenes, " +
              std::to_string(colliding) + " in collision");
}

/// Same configurations twice on two instances: same answers.
inline CaseResult case_collision_determinism(Harness& h) {
  const Scene scene = reference_scene(SceneId::kShelf);
  auto a = h.make<CollisionChecker>(h.default_params(), scene, 5);
  auto b = h.make<CollisionChecker>(h.default_params(), scene, 5);
  const auto qs = h.random_configurations(500, 321);
  for (const auto& q : qs)
    if (a->in_collision(q) != b->in_collision(q) || a->in_collision(q) != b->in_collision(q))
      return fail("different answers at " + str(q));
  return pass();
}

}  // namespace recede::conformance
