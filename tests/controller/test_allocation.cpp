// The control step allocates nothing. Global operator new is replaced by a
// counting one; without a sanitizer malloc itself is interposed as well, because Eigen's
// dynamic storage goes through malloc, not through operator new.
// The replaced operator new is malloc-based, so freeing its memory with free() is correct; GCC
// cannot see that across the replacement and warns.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include "vgt/config.hpp"
#include "vgt/controller/clearance.hpp"
#include "vgt/controller/controller.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VGT_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define VGT_COUNT_MALLOC 0
#endif
#endif
#ifndef VGT_COUNT_MALLOC
#define VGT_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

#if VGT_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  return __libc_realloc(p, n);
}
}
#endif

using namespace vgt;

namespace {

long countDuring(const std::function<void()>& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

}  // namespace

TEST(Allocation, CountingWorks) {
  // The counter must see an allocation, or the zero below proves nothing.
  EXPECT_GT(countDuring([] {
              std::vector<double> v(100);
              v[3] = 1;
            }),
            0);
#if VGT_COUNT_MALLOC
  EXPECT_GT(countDuring([] {
              Eigen::VectorXd v = Eigen::VectorXd::Ones(50);
              EXPECT_EQ(v.sum(), 50);
            }),
            0);
#endif
}

TEST(Allocation, StepsAllocateNothing) {
  for (const char* config : {"sers-8dof", "hyper-30dof", "planar-12dof"}) {
    SCOPED_TRACE(config);
    const auto m = loadManipulator(config);
    for (LimitMode mode : {LimitMode::Stop, LimitMode::Scale, LimitMode::Sns}) {
      ControllerSettings s;
      s.limits.mode = mode;
      s.nullspace.limits = 1.0;
      s.nullspace.ones = 0.01;
      s.obstacles = {SphereObstacle{Eigen::Vector3d(100, 0, 30), 10.0}, CapsuleObstacle{},
                     BoxObstacle{}};
      ResolvedRateController c(*m, s);
      const JointVector phi0 = c.state().phi;
      JointVector goal = c.state().phi;
      goal[0] += 0.05;
      const Twist rate = (Twist() << 0, 0, 6.5, 0, 0.01, 0).finished();
      // Warm up outside the counted region (first-use statics in the libraries).
      c.stepCartesian(rate, ControlFrame::base(), 0.01);
      const long n = countDuring([&] {
        for (int k = 0; k < 150; ++k)
          c.stepCartesian(rate, ControlFrame::base(), 0.03);  // into the limits
        for (int k = 0; k < 20; ++k) c.stepCartesian(rate, ControlFrame::tool(), 0.01);
        for (int k = 0; k < 20; ++k) c.stepVirtualJoint(0, 0.1, 0.01);
        for (int k = 0; k < 20; ++k) c.stepRealJoint(m->realDof() - 1, -1.0, 0.01);
        for (int k = 0; k < 20; ++k) c.stepHold(0.01);
      });
      EXPECT_EQ(n, 0);
      // The finite-difference objectives (2n chain evaluations each): a few steps suffice.
      ControllerSettings fd = s;
      fd.nullspace.manipulability = 0.1;
      fd.nullspace.obstacles = 1.0;
      fd.obstacles = {SphereObstacle{c.state().pose.translation() + Eigen::Vector3d(0, 0, 3), 2.0}};
      c.setSettings(fd);
      EXPECT_EQ(countDuring([&] {
                  for (int k = 0; k < 5; ++k) c.stepCartesian(-rate, ControlFrame::base(), 0.01);
                }),
                0);
      // The clearance engaged: a sphere just above {P}, jogged into (rows, saturation in the
      // null space, the commit's exact check, shortened steps).
      // The member that moves farthest in 80 steps, and a sphere where its midpoint passes,
      // as early on its path as leaves the truss 0.5 in beyond the clearance at the start.
      ASSERT_EQ(c.reset(phi0), KinematicsStatus::Ok);
      std::vector<TrussGeometry> path{m->geometry(phi0)};
      for (int k = 0; k < 80; ++k)
        path.push_back(m->geometry(c.stepCartesian(rate, ControlFrame::base(), 0.01).phi));
      auto mid = [&](const TrussGeometry& g, std::size_t k) -> Eigen::Vector3d {
        return 0.5 * (g.nodes[static_cast<std::size_t>(g.members[k].a)] +
                      g.nodes[static_cast<std::size_t>(g.members[k].b)]);
      };
      std::size_t mover = 0;
      for (std::size_t k = 0; k < path[0].members.size(); ++k)
        if ((mid(path.back(), k) - mid(path[0], k)).norm() >
            (mid(path.back(), mover) - mid(path[0], mover)).norm())
          mover = k;
      Eigen::Vector3d centre = mid(path.back(), mover);
      for (const TrussGeometry& g : path) {
        centre = mid(g, mover);
        if (trussClearance(path[0], {SphereObstacle{centre, 1.0}}).distance > s.clearance + 0.5)
          break;
      }
      ASSERT_EQ(c.reset(phi0), KinematicsStatus::Ok);
      ControllerSettings near = s;
      near.obstacles = {SphereObstacle{centre, 1.0}, BoxObstacle{}, CapsuleObstacle{}};
      c.setSettings(near);
      bool engaged = false;
      EXPECT_EQ(countDuring([&] {
                  for (int k = 0; k < 60; ++k) {
                    const StepResult& r = c.stepCartesian(rate, ControlFrame::base(), 0.01);
                    engaged = engaged || r.status.member >= 0;
                  }
                  for (int k = 0; k < 10; ++k) c.stepRealJoint(m->realDof() - 1, 1.0, 0.01);
                  for (int k = 0; k < 10; ++k) c.stepVirtualJoint(1, 0.2, 0.01);
                }),
                0);
      // On SERS the sphere is known to be reached (tests/controller/test_clearance_constraint.cpp
      // drives the same geometry); the other chains are counted as they come.
      if (std::string(config) == "sers-8dof") {
        EXPECT_TRUE(engaged) << "the clearance never engaged";
      }
      c.setSettings(s);
      ASSERT_TRUE(c.setTarget(goal));
      EXPECT_EQ(countDuring([&] {
                  for (int k = 0; k < 50; ++k) c.stepToTarget(0.01);
                }),
                0);
      Pose d = Pose::Identity();
      d.translation() = Eigen::Vector3d(0, 1, 0);
      ASSERT_TRUE(c.setTarget(d, ControlFrame::tool()));
      EXPECT_EQ(countDuring([&] {
                  for (int k = 0; k < 50; ++k) c.stepToTarget(0.01);
                }),
                0);
    }
  }
}
