// Writing work cells: a written set reads back to the same shapes and names, a save is atomic,
// and a description names its cell relative to its own file (or a built-in cell).
#include "vgt/atomic_file.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/elements/serial_joint.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <unistd.h>
#include <string>

using namespace vgt;
namespace fs = std::filesystem;

namespace {

// The largest difference between two obstacles' parameters; infinity if of different types.
double difference(const Obstacle& x, const Obstacle& y) {
  if (x.index() != y.index()) return std::numeric_limits<double>::infinity();
  if (const auto* s = std::get_if<SphereObstacle>(&x)) {
    const auto& t = std::get<SphereObstacle>(y);
    return std::max((s->centre - t.centre).cwiseAbs().maxCoeff(), std::abs(s->radius - t.radius));
  }
  if (const auto* b = std::get_if<BoxObstacle>(&x)) {
    const auto& c = std::get<BoxObstacle>(y);
    return std::max({(b->pose.matrix() - c.pose.matrix()).cwiseAbs().maxCoeff(),
                     (b->halfExtents - c.halfExtents).cwiseAbs().maxCoeff()});
  }
  const auto& p = std::get<CapsuleObstacle>(x);
  const auto& q = std::get<CapsuleObstacle>(y);
  return std::max({(p.a - q.a).cwiseAbs().maxCoeff(), (p.b - q.b).cwiseAbs().maxCoeff(),
                   std::abs(p.radius - q.radius)});
}

void expectEqual(const ObstacleSet& a, const ObstacleSet& b) {
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.description, b.description);
  for (std::size_t i = 0; i < a.obstacles.size(); ++i)
    EXPECT_LE(difference(a.obstacles[i], b.obstacles[i]), 1e-9) << "obstacle " << i;
}

// Random shapes of every kind, boxes turned about all three axes (pitch inside (-90, 90) deg,
// where rpy is unique).
ObstacleSet randomSet(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-300.0, 300.0), size(0.1, 50.0), ang(-179.0, 179.0),
      pitch(-89.0, 89.0);
  auto point = [&] { return Eigen::Vector3d(pos(rng), pos(rng), pos(rng)); };
  ObstacleSet set;
  set.description = "random \"cell\" ünïcode";
  for (int i = 0; i < count; ++i) {
    switch (i % 3) {
      case 0:
        set.obstacles.push_back(SphereObstacle{point(), size(rng)});
        break;
      case 1: {
        BoxObstacle b;
        b.pose = xyzRpyTransform(
            point(), Eigen::Vector3d(degToRad(ang(rng)), degToRad(pitch(rng)), degToRad(ang(rng))));
        b.halfExtents = Eigen::Vector3d(size(rng), size(rng), size(rng));
        set.obstacles.push_back(b);
        break;
      }
      default:
        set.obstacles.push_back(CapsuleObstacle{point(), point(), size(rng)});
    }
    set.names.push_back("shape " + std::to_string(i) + (i % 2 ? " \"quoted\"" : ""));
  }
  return set;
}

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() /
          ("vgt-cell-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, ec);
    fs::remove_all(dir, ec);
  }
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(ObstacleWriter, WrittenSetsReadBackEqual) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const ObstacleSet set = randomSet(seed, 9);
    expectEqual(parseObstacleSet(writeObstacleSet(set), "written"), set);
  }
}

TEST(ObstacleWriter, TheShippedExampleReadsBackEqualAndTheEmptySetIsAFile) {
  const ObstacleSet example =
      loadObstacleSet(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json");
  ASSERT_EQ(example.obstacles.size(), 3U);
  expectEqual(parseObstacleSet(writeObstacleSet(example), "written"), example);
  const ObstacleSet empty;
  EXPECT_TRUE(parseObstacleSet(writeObstacleSet(empty), "written").obstacles.empty());
}

TEST(ObstacleWriter, UnnamedObstaclesGetTheNamesTheReaderGives) {
  ObstacleSet set;
  set.obstacles = {SphereObstacle{}, SphereObstacle{}};
  set.names = {"", "tank"};
  const ObstacleSet back = parseObstacleSet(writeObstacleSet(set), "written");
  EXPECT_EQ(back.names, (std::vector<std::string>{"obstacle 1", "tank"}));
  // The reader does the same with a name given empty.
  EXPECT_EQ(parseObstacleSet(R"({"format": "vgt-obstacles", "version": 1, "obstacles": [
      {"type": "sphere", "name": "", "centre": [0, 0, 0], "radius": 1}]})",
                             "empty.json")
                .names,
            std::vector<std::string>{"obstacle 1"});
}

TEST(ObstacleWriter, SavesAtomicallyAndAFailedSaveKeepsTheOldFile) {
  const TempDir t;
  const std::string path = (t.dir / "cell.json").string();
  const ObstacleSet first = randomSet(7, 3), second = randomSet(8, 5);
  ASSERT_TRUE(saveObstacleSet(path, first).ok());
  expectEqual(loadObstacleSet(path), first);
  const std::string before = readAll(path);
  // The directory cannot be written: made so by the save's own fault hook, since chmod does
  // not stop root.
  detail::setSaveFaultHook(
      [](detail::SaveStep step) { return step == detail::SaveStep::Create ? EACCES : 0; });
  const Result<> r = saveObstacleSet(path, second);
  detail::setSaveFaultHook(nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find(path), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("Permission denied"), std::string::npos) << r.error();
  // Failing at the last step but one, the rename, leaves the old file and no temporary.
  detail::setSaveFaultHook(
      [](detail::SaveStep step) { return step == detail::SaveStep::Rename ? EIO : 0; });
  EXPECT_FALSE(saveObstacleSet(path, second).ok());
  detail::setSaveFaultHook(nullptr);
  EXPECT_EQ(std::distance(fs::directory_iterator(t.dir), fs::directory_iterator()), 1);
  EXPECT_EQ(readAll(path), before);
}

TEST(ManipulatorCell, ADescriptionNamesItsCellRelativeToItsFile) {
  const TempDir t;
  fs::create_directories(t.dir / "obstacles");
  fs::copy_file(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json",
                t.dir / "obstacles" / "cell.json");
  std::string text = builtinConfigText("sers-8dof");
  text.insert(text.rfind('}'), ", \"cell\": \"obstacles/cell.json\"\n");
  std::ofstream(t.dir / "arm.json") << text;
  const auto m = loadManipulatorFile((t.dir / "arm.json").string());
  EXPECT_EQ(m->cell, (t.dir / "obstacles" / "cell.json").string());
  EXPECT_FALSE(m->cellBuiltin);
  const auto cell = loadManipulatorCell(*m);
  ASSERT_TRUE(cell.has_value());
  expectEqual(*cell, loadObstacleSet(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json"));

  // A cell that is not there: its file and the reason.
  fs::remove(t.dir / "obstacles" / "cell.json");
  try {
    loadManipulatorCell(*m);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), (t.dir / "obstacles" / "cell.json").string());
  }
}

TEST(ManipulatorCell, BadCellFieldsAreNamed) {
  std::string text = builtinConfigText("sers-8dof");
  text.insert(text.rfind('}'), ", \"cell\": 3\n");
  try {
    parseManipulator(text, "arm.json");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "/cell");
  }
  text = builtinConfigText("sers-8dof");
  text.insert(text.rfind('}'), ", \"cell\": \"\"\n");
  EXPECT_THROW(parseManipulator(text, "arm.json"), ConfigError);
}

TEST(ManipulatorCell, TheBuiltInCellsAreTheShippedFiles) {
  expectEqual(parseObstacleSet(builtinCellText("obstacles/sers-cell.json"), "built-in"),
              loadObstacleSet(VGT_SOURCE_DIR "/resources/configs/obstacles/sers-cell.json"));
  EXPECT_TRUE(builtinCellText("obstacles/none.json").empty());
  // The paper's arm names no cell: its runs meet no obstacle.
  EXPECT_TRUE(loadManipulator("sers-8dof")->cell.empty());
  EXPECT_FALSE(loadManipulatorCell(*loadManipulator("sers-8dof")).has_value());
}
