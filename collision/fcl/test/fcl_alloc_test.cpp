// recede's side of in_collision / motion_valid allocates nothing after set-up (global operator new
// is counted). FCL 0.7's own narrow phase is outside this guarantee: its libccd GJK path creates
// temporary support objects with `new` for every primitive pair it tests (about 20 per Panda query
// near obstacles, measured); so the counted queries here are ones every pair of which the backend's
// bounding-sphere cull settles, which exercises FK, placement, culling and the motion-check loop.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"

namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace recede::collision {
namespace {

TEST(FclAlloc, QueriesDoNotAllocate) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < 10; ++k) {
    Obstacle b;
    b.name = "b" + std::to_string(k);
    b.shape.type = k % 2 ? ShapeType::kBox : ShapeType::kCylinder;
    b.shape.size = {0.2, 0.2, 0.2};
    b.shape.radius = 0.08;
    b.shape.length = 0.3;
    b.X_WO.p = {3.0 + 0.05 * k, -0.4 + 0.08 * k, 0.1 * k};  // beyond the arm's reach
    obstacles.push_back(b);
  }
  FclOptions options;
  options.self_collision = false;
  FclChecker c(robot, Scene(obstacles), options);
  JointVector a(7), b(7);
  a << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  b << 1.0, 0.3, 0.5, -1.5, 0.4, 2.0, 0.0;
  (void)c.in_collision(a);  // warm-up
  (void)c.motion_valid(a, b, 0.01);
  const long before = g_allocations.load();
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    const JointVector q = a + (b - a) * (k / 199.0);
    hits += c.in_collision(q) ? 1 : 0;
  }
  EXPECT_TRUE(c.motion_valid(a, b, 0.005));
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(hits, 0);
  EXPECT_GE(c.checks(), 400u);
}

}  // namespace
}  // namespace recede::collision
