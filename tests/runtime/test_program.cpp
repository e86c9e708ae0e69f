// Programs: JSON validation with file, path and reason; atomic saves; playback through the
// position control, paused by the deadman.
#include "runtime_fixture.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace vgt;
using vgt::test::maxAbsDiff;
using vgt::test::RuntimeFixture;
namespace fs = std::filesystem;

namespace {

std::string validText() {
  return R"({
    "format": "vgt-program", "version": 1, "name": "demo", "manipulator": "sers-8dof",
    "units": {"length": "in", "angle": "deg"},
    "waypoints": [
      {"name": "start", "real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62], "speed": 0.5, "dwell": 0.2},
      {"name": "up", "real": [10, 20, 45, 46, 44, 34.62, 34, 35], "target": "real"}
    ]
  })";
}

struct ProgramErrorCase {
  const char* name;
  std::string edit;  // a JSON merge patch applied to the valid program
  std::string path;
  std::string reason;
};

class ProgramErrors : public ::testing::TestWithParam<ProgramErrorCase> {};

TEST_P(ProgramErrors, NameFilePathAndReason) {
  const auto m = loadManipulator("sers-8dof");
  const ProgramErrorCase& c = GetParam();
  std::string text;
  if (c.edit.rfind("RAW:", 0) == 0) {
    text = c.edit.substr(4);
  } else {
    nlohmann::json doc = nlohmann::json::parse(validText());
    doc.merge_patch(nlohmann::json::parse(c.edit));
    text = doc.dump();
  }
  try {
    parseProgram(text, "cell.json", *m);
    FAIL() << "accepted: " << text;
  } catch (const ProgramError& e) {
    EXPECT_EQ(e.file(), "cell.json");
    EXPECT_EQ(e.path(), c.path) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Json, ProgramErrors,
    ::testing::Values(
        ProgramErrorCase{"NotJson", "RAW:{\"format\": ", "", "not valid JSON"},
        ProgramErrorCase{"WrongFormat", R"({"format": "vgt-manipulator"})", "/format",
                         "vgt-program"},
        ProgramErrorCase{"FutureVersion", R"({"version": 2})", "/version", "unsupported version 2"},
        ProgramErrorCase{"MissingWaypoints", R"({"waypoints": null})", "/waypoints",
                         "required field is missing"},
        ProgramErrorCase{"OtherManipulator", R"({"manipulator": "hyper-30dof"})", "/manipulator",
                         "hyper-30dof"},
        ProgramErrorCase{"UnknownField", R"({"colour": "red"})", "/colour", "unknown field"},
        ProgramErrorCase{"WrongJointCount", R"({"waypoints": [{"real": [0, 1, 45]}]})",
                         "/waypoints/0/real", "expected 8 real joints"},
        ProgramErrorCase{"NotANumber",
                         R"({"waypoints": [{"real": [0, 1, 45, 45, "x", 34.62, 34.62, 34.62]}]})",
                         "/waypoints/0/real/4", "expected a number"},
        ProgramErrorCase{"OutsideLimits",
                         R"({"waypoints": [{"real": [0, 1, 45, 45, 60, 34.62, 34.62, 34.62]}]})",
                         "/waypoints/0/real", "L31 = 60 is outside its limits [39, 55.5]"},
        ProgramErrorCase{
            "SpeedOutOfRange",
            R"({"waypoints": [{"real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62], "speed": 1.5}]})",
            "/waypoints/0/speed", "(0, 1]"},
        ProgramErrorCase{
            "NegativeDwell",
            R"({"waypoints": [{"real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62], "dwell": -1}]})",
            "/waypoints/0/dwell", "must not be negative"},
        ProgramErrorCase{"NoTarget", R"({"waypoints": [{"name": "empty"}]})", "/waypoints/0",
                         "at least one of"},
        ProgramErrorCase{
            "TargetAbsent",
            R"({"waypoints": [{"real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62], "target": "pose"}]})",
            "/waypoints/0/target", "no \"pose\""}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Program, ParsesUnitsAndDefaults) {
  const auto m = loadManipulator("sers-8dof");
  const Program p = parseProgram(validText(), "demo.json", *m);
  ASSERT_EQ(p.waypoints.size(), 2U);
  EXPECT_EQ(p.name, "demo");
  EXPECT_EQ(p.waypoints[0].target, MoveTarget::Kind::Real);
  EXPECT_DOUBLE_EQ(p.waypoints[0].speed, 0.5);
  EXPECT_DOUBLE_EQ(p.waypoints[0].dwell, 0.2);
  EXPECT_DOUBLE_EQ((*p.waypoints[1].realJoints)[1], degToRad(20.0));  // degrees in the file
  EXPECT_DOUBLE_EQ((*p.waypoints[1].realJoints)[3], 46.0);
  EXPECT_DOUBLE_EQ(p.waypoints[1].speed, 0.25);
}

TEST(Program, ReadsTheConsolesOldSpellingOfPhi) {
  // Before the console and the runtime shared this format, the console wrote Phi as "phi" (and
  // no "target"); such files load as they are, and Phi means what "virtual" means.
  const auto m = loadManipulator("sers-8dof");
  const std::string wp = R"("real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62],
      "pose": {"xyz": [218.69, 0, 3.82], "rpy": [90, -1, 0]}, "speed": 0.5, "dwell": 1.0})";
  const std::string head = R"({"format": "vgt-program", "version": 1, "manipulator": "sers-8dof",
      "units": {"length": "in", "angle": "deg"}, "waypoints": [{"name": "P1", )";
  const Program old = parseProgram(
      head + R"("phi": [0, 1, 0, 0, 26.64, 0, 0, 20.72], )" + wp + "]}", "old.json", *m);
  const Program now = parseProgram(
      head + R"("virtual": [0, 1, 0, 0, 26.64, 0, 0, 20.72], )" + wp + "]}", "new.json", *m);
  ASSERT_EQ(old.waypoints.size(), 1U);
  ASSERT_TRUE(old.waypoints[0].virtualJoints);
  EXPECT_EQ(*old.waypoints[0].virtualJoints, *now.waypoints[0].virtualJoints);
  EXPECT_NEAR((*old.waypoints[0].virtualJoints)[1], degToRad(1.0), 1e-15);
  EXPECT_EQ(old.waypoints[0].target, MoveTarget::Kind::Virtual);
  // Written back, it uses today's name.
  EXPECT_NE(serializeProgram(old, *m).find("\"virtual\""), std::string::npos);
  EXPECT_EQ(serializeProgram(old, *m).find("\"phi\""), std::string::npos);
  try {
    parseProgram(
        head +
            R"("phi": [0, 1, 0, 0, 26.64, 0, 0, 20.72], "virtual": [0, 1, 0, 0, 26.64, 0, 0, 20.72], )" +
            wp + "]}",
        "both.json", *m);
    FAIL() << "accepted both \"phi\" and \"virtual\"";
  } catch (const ProgramError& e) {
    EXPECT_EQ(e.path(), "/waypoints/0/phi");
  }
}

class ProgramFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("vgt-program-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  fs::path dir;
  std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
};

TEST_F(ProgramFiles, SaveLoadRoundTrip) {
  Program p;
  p.name = "taught";
  JointVector phi = m->neutralVirtual();
  JointVector real;
  ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
  ASSERT_EQ(m->virtualToReal(phi, real), KinematicsStatus::Ok);
  p.waypoints.push_back(teachWaypoint("A", *m, phi, real));
  p.waypoints.back().dwell = 1.5;
  phi[0] += 0.2;
  ASSERT_EQ(m->virtualToReal(phi, real), KinematicsStatus::Ok);
  p.waypoints.push_back(teachWaypoint("B", *m, phi, real));
  p.waypoints.back().target = MoveTarget::Kind::Cartesian;
  const fs::path file = dir / "prog.json";
  ASSERT_TRUE(saveProgramFile(p, *m, file.string()).ok());
  const Program q = loadProgramFile(file.string(), *m);
  ASSERT_EQ(q.waypoints.size(), 2U);
  EXPECT_EQ(q.waypoints[1].name, "B");
  EXPECT_EQ(q.waypoints[1].target, MoveTarget::Kind::Cartesian);
  EXPECT_DOUBLE_EQ(q.waypoints[0].dwell, 1.5);
  EXPECT_LT(maxAbsDiff(*q.waypoints[1].virtualJoints, phi), 1e-12);
  EXPECT_LT(maxAbsDiff(*q.waypoints[1].realJoints, real), 1e-12);
  EXPECT_TRUE(q.waypoints[1].pose->isApprox(*p.waypoints[1].pose, 1e-12));
}

TEST_F(ProgramFiles, FailedSaveLeavesTheOldFileUntouched) {
  const fs::path file = dir / "prog.json";
  Program good = parseProgram(validText(), "x", *m);
  ASSERT_TRUE(saveProgramFile(good, *m, file.string()).ok());
  const std::string before = read(file);
  // An invalid program (a NaN joint) is refused before anything is written.
  Program bad = good;
  (*bad.waypoints[0].realJoints)[2] = std::nan("");
  const Result<> refused = saveProgramFile(bad, *m, file.string());
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find(file.string()), std::string::npos) << refused.error();
  EXPECT_EQ(read(file), before);
  // Nor does an unwritable destination disturb anything.
  const Result<> unwritable = saveProgramFile(good, *m, (dir / "missing" / "prog.json").string());
  EXPECT_FALSE(unwritable.ok());
  EXPECT_NE(unwritable.error().find("missing"), std::string::npos) << unwritable.error();
  EXPECT_EQ(read(file), before);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(ProgramFiles, SaveReplacesAtomically) {
  const fs::path file = dir / "prog.json";
  Program a = parseProgram(validText(), "x", *m);
  ASSERT_TRUE(saveProgramFile(a, *m, file.string()).ok());
  // A reader that opened the old file keeps reading the old contents: rename replaces the
  // directory entry, never the bytes under an open file.
  std::ifstream old(file);
  a.name = "renamed";
  ASSERT_TRUE(saveProgramFile(a, *m, file.string()).ok());
  std::stringstream ss;
  ss << old.rdbuf();
  EXPECT_NE(ss.str().find("\"demo\""), std::string::npos);
  EXPECT_EQ(loadProgramFile(file.string(), *m).name, "renamed");
}

TEST_F(ProgramFiles, MissingFileNamesTheFile) {
  try {
    loadProgramFile((dir / "nope.json").string(), *m);
    FAIL();
  } catch (const ProgramError& e) {
    EXPECT_NE(e.file().find("nope.json"), std::string::npos);
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
}

// ---- playback ----------------------------------------------------------------------------------

TEST_F(RuntimeFixture, PlaysAProgramWithDwellsAndDeadmanPauses) {
  connectAndEnable();
  const JointVector phi0 = runtime->snapshot().phi;
  auto program = std::make_shared<Program>();
  program->manipulator = manipulator->name();
  JointVector phi = phi0, real;
  phi[0] += degToRad(8.0);
  phi[7] += 1.0;
  ASSERT_EQ(manipulator->virtualToReal(phi, real), KinematicsStatus::Ok);
  program->waypoints.push_back(teachWaypoint("A", *manipulator, phi, real));
  program->waypoints.back().speed = 1.0;
  program->waypoints.back().dwell = 0.5;
  ASSERT_EQ(manipulator->virtualToReal(phi0, real), KinematicsStatus::Ok);
  program->waypoints.push_back(teachWaypoint("home", *manipulator, phi0, real));
  program->waypoints.back().target = MoveTarget::Kind::Real;

  runtime->playProgram(program);
  step();
  ASSERT_EQ(mode(), Mode::PlayingProgram);
  // Hold-to-run until the first waypoint's dwell starts.
  int n = stepUntil(
      [&] {
        runtime->deadman();
        return runtime->snapshot().dwelling;
      },
      5000);
  ASSERT_GT(n, 0);
  EXPECT_LT(maxAbsDiff(runtime->snapshot().phi, phi), test::kJointTargetTolerance);
  EXPECT_EQ(runtime->snapshot().programIndex, 0);
  // Release during the dwell: paused, the dwell does not run out.
  step(cyclesFor(1.0));
  EXPECT_TRUE(runtime->snapshot().paused);
  EXPECT_TRUE(runtime->snapshot().dwelling);
  // Hold again: the rest of the dwell (about 0.35 s), then the second waypoint.
  int dwellCycles = stepUntil(
      [&] {
        runtime->deadman();
        return !runtime->snapshot().dwelling;
      },
      5000);
  EXPECT_GE(dwellCycles, cyclesFor(0.5) - cyclesFor(runtime->config().deadmanTimeout) - 2);
  EXPECT_LE(dwellCycles, cyclesFor(0.5));
  EXPECT_EQ(runtime->snapshot().programIndex, 1);
  n = stepUntil(
      [&] {
        runtime->deadman();
        return mode() == Mode::Enabled;
      },
      5000);
  ASSERT_GT(n, 0);
  EXPECT_LT(maxAbsDiff(runtime->snapshot().realCommanded, real), 1e-6);
  EXPECT_TRUE(sawEvent(EventKind::Program, "program finished"));
  EXPECT_TRUE(sawEvent(EventKind::Deadman, "paused"));
}

TEST_F(RuntimeFixture, SingleStepPlaysOneWaypoint) {
  connectAndEnable();
  auto program = std::make_shared<Program>();
  JointVector phi = runtime->snapshot().phi, real;
  for (int k = 0; k < 3; ++k) {
    phi[0] += degToRad(2.0);
    ASSERT_EQ(manipulator->virtualToReal(phi, real), KinematicsStatus::Ok);
    program->waypoints.push_back(teachWaypoint("P" + std::to_string(k), *manipulator, phi, real));
  }
  runtime->playProgram(program, 1, true);
  const int n = stepUntil(
      [&] {
        runtime->deadman();
        return mode() == Mode::Enabled;
      },
      5000);
  ASSERT_GT(n, 0);
  EXPECT_LT(maxAbsDiff(runtime->snapshot().phi, *program->waypoints[1].virtualJoints), 1e-9);
  EXPECT_TRUE(sawEvent(EventKind::Program, "step done"));
}

}  // namespace
