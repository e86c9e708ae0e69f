// The control cycle does not allocate: operator new is counted while the loop is stepped
// (jogging, holding, moving to a target, with events and snapshots), and must stay at zero.
// The replaced operator delete frees what the replaced operator new malloc'ed; GCC 12 at -O2
// sees free() on a pointer from `new` after inlining and warns falsely.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include "runtime_fixture.hpp"

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>

#include <unistd.h>

namespace {
thread_local bool tCounting = false;
std::atomic<long> gAllocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (tCounting) gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
// The nothrow forms too (std::stable_sort's temporary buffer uses them), so that every new
// of this binary pairs with the delete below; otherwise ASan sees its own new freed by free().
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (tCounting) gAllocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return operator new(n, t);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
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

using namespace vgt;
using vgt::test::RuntimeFixture;

namespace {

class CycleAllocations : public RuntimeFixture, public ::testing::WithParamInterface<bool> {
 protected:
  void SetUp() override {
    useFake = !GetParam();
    build();
  }
  // Step with counting on; commands are posted by the "GUI" outside the count.
  long countedSteps(int n) {
    const long before = gAllocations.load();
    for (int i = 0; i < n; ++i) {
      tCounting = true;
      runtime->step();
      tCounting = false;
    }
    return gAllocations.load() - before;
  }
};

TEST_P(CycleAllocations, NoneWhileJoggingHoldingAndMoving) {
  connectAndEnable();
  long total = 0;
  for (int i = 0; i < 20; ++i) {
    runtime->jogCartesian((Twist() << 0.5, 0, 1.0, 0, 0.02, 0).finished(), {});
    total += countedSteps(10);
  }
  total += countedSteps(60);  // deadman released: back to Enabled, holding
  for (int i = 0; i < 20; ++i) {
    runtime->jogReal(6, 1.0);
    total += countedSteps(10);
  }
  total += countedSteps(60);
  MoveTarget t;
  t.joints = runtime->snapshot().phi;
  t.joints[0] += 0.05;
  runtime->moveTo(t);
  for (int i = 0; i < 100 && runtime->snapshot().mode == Mode::MovingToTarget; ++i) {
    runtime->deadman();
    total += countedSteps(5);
  }
  EXPECT_EQ(runtime->snapshot().mode, Mode::Enabled);
  EXPECT_EQ(total, 0);
}

TEST_P(CycleAllocations, NoneWhileRecoveringAJointFromOutsideItsLimits) {
  // L11 (index 2) stands at 57 in, max 55.5: the permission is granted outside the count (an
  // operator's request may allocate its error text); the recovery jog, the refused jogs and
  // the end of the recovery are counted.
  SimBackendOptions o;
  JointVector start = *loadManipulator("sers-8dof")->startReal;
  start[2] = 57.0;
  o.start = start;
  build(o);
  runtime->step(3);
  runtime->permitRecovery(2);
  runtime->step();
  runtime->resetFault();
  runtime->step(2);
  runtime->enable();
  runtime->step();
  ASSERT_EQ(runtime->snapshot().mode, Mode::Enabled);
  ASSERT_EQ(runtime->snapshot().recoveryJoint, 2);
  long total = 0;
  for (int i = 0; i < 5; ++i) {
    runtime->jogCartesian((Twist() << 0, 0, 1.0, 0, 0, 0).finished(), {});  // refused
    total += countedSteps(10);
  }
  runtime->stopMotion();
  total += countedSteps(1);
  for (int i = 0; i < 120 && runtime->snapshot().recoveryJoint >= 0; ++i) {
    runtime->jogReal(2, -1.0);
    total += countedSteps(10);
  }
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);
  total += countedSteps(60);
  EXPECT_NE(runtime->snapshot().mode, Mode::Fault) << runtime->snapshot().faultText;
  EXPECT_EQ(total, 0);
}

TEST_P(CycleAllocations, NoneWithTheCellInTheFinalCheck) {
  // The example cell, set outside the count (the guard is built on the caller's thread); its
  // swap into the loop, the clearance of every command and the hold at arm are counted.
  const ObstacleSet cell =
      loadObstacleSet(std::string(VGT_SOURCE_DIR) + "/resources/configs/obstacles/sers-cell.json");
  ASSERT_FALSE(cell.obstacles.empty());
  runtime->setCell(cell, kDefaultClearance);
  long total = countedSteps(1);
  connectAndEnable();
  for (int i = 0; i < 20; ++i) {
    runtime->jogCartesian((Twist() << 0.5, 0, 1.0, 0, 0.02, 0).finished(), {});
    total += countedSteps(10);
  }
  for (int i = 0; i < 20; ++i) {
    runtime->jogReal(6, 1.0);
    total += countedSteps(10);
  }
  ASSERT_NE(runtime->snapshot().mode, Mode::Fault) << runtime->snapshot().faultText;
  EXPECT_EQ(total, 0);
}

TEST_P(CycleAllocations, NoneWhileRecording) {
  // The session recorder's hand-off on the loop's side (each cycle, each event, each command
  // it picks up) is counted; the writer thread, which encodes and writes, is not the loop.
  const auto path = std::filesystem::temp_directory_path() /
                    ("vgt-alloc-" + std::to_string(::getpid()) + ".mcap");
  std::filesystem::remove(path);
  ASSERT_TRUE(runtime->startRecording(path.string()));
  long total = countedSteps(1);
  connectAndEnable();
  for (int i = 0; i < 20; ++i) {
    runtime->jogCartesian((Twist() << 0.5, 0, 1.0, 0, 0.02, 0).finished(), {});
    total += countedSteps(10);
  }
  runtime->setSpeedOverride(0.5);
  total += countedSteps(60);
  for (int i = 0; i < 20; ++i) {
    runtime->jogReal(6, i < 10 ? 1.0 : -1.0);
    total += countedSteps(10);
  }
  MoveTarget t;
  t.joints = runtime->snapshot().phi;
  t.joints[0] += 0.02;
  runtime->moveTo(t);
  for (int i = 0; i < 40; ++i) {
    runtime->deadman();
    total += countedSteps(5);
  }
  runtime->emergencyStop();
  total += countedSteps(3);
  runtime->resetFault();
  total += countedSteps(3);
  runtime->enable();
  total += countedSteps(3);
  ASSERT_TRUE(runtime->stopRecording());
  std::filesystem::remove(path);
  EXPECT_EQ(total, 0);
}

TEST(CycleAllocationsCheck, TheCounterCounts) {
  // The check above can fail: an allocation under counting is seen.
  // The pointer goes through a volatile so that the optimizer cannot elide the new/delete pair.
  static int* volatile sink = nullptr;
  const long before = gAllocations.load();
  tCounting = true;
  sink = new int(3);
  tCounting = false;
  delete sink;
  EXPECT_EQ(gAllocations.load() - before, 1);
}

INSTANTIATE_TEST_SUITE_P(Laws, CycleAllocations, ::testing::Values(false, true), [](const auto& p) {
  return std::string(p.param ? "ResolvedRateLaw" : "SimpleRateLaw");
});

}  // namespace
