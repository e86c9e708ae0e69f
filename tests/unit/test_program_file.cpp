// Program files as input: bounded reads, named overflow and version errors, speeds and dwells
// in range, and waypoints whose virtual and real joints agree; saves through the atomic save.
#include "vgt/atomic_file.hpp"
#include "vgt/config.hpp"
#include "vgt/runtime/program.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

using namespace vgt;
namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

class ProgramFile : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
    // The virtual joints of the start, written in full precision: they agree with its real
    // joints to rounding.
    virtualText = "[";
    for (int k = 0; k < phi.size(); ++k)
      virtualText += (k ? ", " : "") + num(m->virtualIsAngle(k) ? radToDeg(phi[k]) : phi[k]);
    virtualText += "]";
  }
  // A one-waypoint program; `fields` goes inside the waypoint.
  std::string program(const std::string& fields, const std::string& version = "1") const {
    return R"({"format": "vgt-program", "version": )" + version +
           R"(, "manipulator": "sers-8dof", "units": {"length": "in", "angle": "deg"}, "waypoints": [{)" +
           fields + "}]}";
  }
  std::string errorOf(const std::string& text) const {
    try {
      parseProgram(text, "prog.json", *m);
    } catch (const ProgramError& e) {
      EXPECT_EQ(e.file(), "prog.json");
      EXPECT_NE(std::string(e.what()).find("prog.json"), std::string::npos);
      return e.path() + ": " + e.reason();
    }
    return "no error";
  }
  std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  JointVector phi;
  std::string virtualText;
  const std::string real = R"("real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62])";
};

}  // namespace

TEST_F(ProgramFile, SpeedsLieInZeroToOneWithAFloor) {
  EXPECT_EQ(errorOf(program(real + R"(, "speed": 1e-300)")),
            "/waypoints/0/speed: must lie in (0, 1], at least 0.001, found 1e-300");
  EXPECT_EQ(errorOf(program(real + R"(, "speed": 0)")),
            "/waypoints/0/speed: must lie in (0, 1], at least 0.001, found 0");
  EXPECT_EQ(errorOf(program(real + R"(, "speed": -0.5)")),
            "/waypoints/0/speed: must lie in (0, 1], at least 0.001, found -0.5");
  EXPECT_EQ(errorOf(program(real + R"(, "speed": 0.001)")), "no error");
  EXPECT_EQ(errorOf(program(real + R"(, "speed": 1)")), "no error");
}

TEST_F(ProgramFile, DwellsAreBounded) {
  EXPECT_EQ(errorOf(program(real + R"(, "dwell": 1e300)")),
            "/waypoints/0/dwell: must not exceed 3600 s, found 1e+300");
  EXPECT_EQ(errorOf(program(real + R"(, "dwell": 3600)")), "no error");
}

TEST_F(ProgramFile, OverflowAndWrappedVersionsAreNamed) {
  EXPECT_EQ(errorOf(program(real + R"(, "speed": 1e999)"))
                .rfind("/waypoints/0/speed: number out of range", 0),
            0u);
  EXPECT_EQ(errorOf(program(R"("real": [0, 1, 45, 45, 45, 34.62, -1e999, 34.62])"))
                .rfind("/waypoints/0/real/6: number out of range", 0),
            0u);
  EXPECT_EQ(errorOf(program(real, "4294967297")),
            "/version: unsupported version 4294967297 (this build reads version 1)");
  EXPECT_EQ(errorOf(program(real, "1e999")).rfind("/version: number out of range", 0), 0u);
}

TEST_F(ProgramFile, PosesOfAPlausibleMagnitude) {
  EXPECT_EQ(errorOf(program(R"("pose": {"xyz": [1e308, 0, 0], "rpy": [0, 0, 0]})")),
            "/waypoints/0/pose/xyz/0: must lie in [-10000, 10000] in, found 1e+308");
  EXPECT_EQ(errorOf(program(R"("pose": {"xyz": [0, 0, 0], "rpy": [0, 0, 400]})")),
            "/waypoints/0/pose/rpy/2: must lie in [-360, 360] deg, found 400");
}

TEST_F(ProgramFile, VirtualAndRealJointsMustAgree) {
  EXPECT_EQ(errorOf(program(R"("virtual": )" + virtualText + ", " + real)), "no error");
  EXPECT_EQ(errorOf(program(R"("virtual": )" + virtualText +
                            R"(, "real": [0.04, 1, 45, 45, 45, 34.62, 34.62, 34.62])")),
            "no error");
  // L21 half an inch off: the virtual joints need 45, the real joints say 45.5.
  const std::string off = R"("real": [0, 1, 45, 45.5, 45, 34.62, 34.62, 34.62])";
  const std::string e = errorOf(program(R"("virtual": )" + virtualText + ", " + off));
  EXPECT_EQ(e.rfind("/waypoints/0/real: the virtual joints need L21 = 45", 0), 0u) << e;
  EXPECT_NE(e.find("the real joints give 45.5 (tolerance 0.05 in)"), std::string::npos) << e;
  // Just inside the tolerance is accepted, just outside refused: the stated tolerance holds.
  EXPECT_EQ(errorOf(program(R"("virtual": )" + virtualText +
                            R"(, "real": [0, 1, 45, 45.049, 45, 34.62, 34.62, 34.62])")),
            "no error");
  EXPECT_NE(errorOf(program(R"("virtual": )" + virtualText +
                            R"(, "real": [0, 1, 45, 45.051, 45, 34.62, 34.62, 34.62])")),
            "no error");
  // An angle: theta1 off by 0.06 deg against a tolerance of 0.05 deg.
  EXPECT_NE(errorOf(program(R"("virtual": )" + virtualText +
                            R"(, "real": [0.06, 1, 45, 45, 45, 34.62, 34.62, 34.62])"))
                .find("theta1"),
            std::string::npos);
}

TEST_F(ProgramFile, OnlyARegularFileIsRead) {
  const std::string fifo =
      (fs::temp_directory_path() / ("vgt_test_prog_fifo_" + std::to_string(::getpid()))).string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ::alarm(10);  // a blocking open would end the test here instead of hanging it
  try {
    loadProgramFile(fifo, *m);
    ADD_FAILURE() << "a FIFO loaded";
  } catch (const ProgramError& e) {
    EXPECT_EQ(e.file(), fifo);
    EXPECT_EQ(e.reason(), "not a regular file (a FIFO)");
  }
  try {
    loadProgramFile("/dev/zero", *m);
    ADD_FAILURE() << "/dev/zero loaded";
  } catch (const ProgramError& e) {
    EXPECT_EQ(e.reason(), "not a regular file (a character device)");
  }
  ::alarm(0);
  fs::remove(fifo);
}

TEST_F(ProgramFile, SaveGoesThroughTheAtomicSave) {
  const fs::path dir =
      fs::temp_directory_path() / ("vgt-program-file-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "p.json").string();
  Program p = parseProgram(program(real), "x", *m);
  ASSERT_TRUE(saveProgramFile(p, *m, path).ok());
  const Program before = loadProgramFile(path, *m);
  // A failing fsync: the save is refused with the file and the reason, the old program stays.
  detail::setSaveFaultHook(
      [](detail::SaveStep s) { return s == detail::SaveStep::Sync ? ENOSPC : 0; });
  p.waypoints[0].speed = 0.75;
  const Result<> saved = saveProgramFile(p, *m, path);
  EXPECT_FALSE(saved.ok()) << "saved despite a failing fsync";
  EXPECT_NE(saved.error().find("fsync failed: No space left on device"), std::string::npos)
      << saved.error();
  detail::setSaveFaultHook(nullptr);
  EXPECT_DOUBLE_EQ(loadProgramFile(path, *m).waypoints[0].speed, before.waypoints[0].speed);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}
