// Manipulator description format: every kind of bad file is reported with
// the file, the JSON pointer of the offending field and a reason a person can act on; the
// built-in descriptions and files on disk load.

#include "vgt/config.hpp"
#include "vgt/elements/serial_joint.hpp"
#include "vgt/input_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using namespace vgt;

// A valid description written for these tests (the SERS of Sec. 4.1), so that each bad file
// below differs from a file known to load by exactly one edit.
const std::string kValid = R"({
  "format": "vgt-manipulator",
  "version": 1,
  "name": "test-sers",
  "units": {"length": "in", "angle": "deg"},
  "chain": [
    {"type": "revolute", "name": "theta1", "dh": {"alpha": 0, "a": 0, "d": 0}, "limits": {"min": -180, "max": 180}},
    {"type": "revolute", "name": "theta2", "dh": {"alpha": 90, "a": 0, "d": 0}, "limits": {"min": 1, "max": 90}},
    {"type": "static", "name": "H1", "xyz": [64.0, 0, 0]},
    {"type": "double_octahedral", "name": "module1", "L0": 36.0, "S": 4.75, "L": 34.0, "L_MIN": 39.0, "L_MAX": 55.5},
    {"type": "static", "name": "H2", "xyz": [60.0, 0, 0]},
    {"type": "double_octahedral", "name": "module2", "L0": 27.7, "S": 3.70, "L": 26.3, "L_MIN": 29.5, "L_MAX": 39.3}
  ],
  "tool": {"xyz": [0, 0, 0], "rpy": [0, 0, 0], "controlled": ["vx", "vy", "vz", "wy", "wz"]},
  "start": {"real": [0, 1, 45, 45, 45, 34.62, 34.62, 34.62]}
})";

// A temporary file that removes itself; each test writes its own.
class TempFile {
 public:
  explicit TempFile(const std::string& text) {
    static int counter = 0;
    path_ =
        (std::filesystem::temp_directory_path() / ("vgt_test_config_" + std::to_string(::getpid()) +
                                                   "_" + std::to_string(counter++) + ".json"))
            .string();
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// kValid with one substring replaced; fails the test if the substring is not there, so a
// typo in a test cannot silently leave the file valid.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the base description";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

bool contains(const std::string& haystack, const std::string& needle) {
  std::string h = haystack, n = needle;
  std::transform(h.begin(), h.end(), h.begin(), [](unsigned char c) { return std::tolower(c); });
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  return h.find(n) != std::string::npos;
}

struct Expected {
  std::string path;
  std::vector<std::string> reasonWords;  // each must appear in reason()
};

// Loads `text` from a file and checks the error's file, JSON pointer and reason.
void expectConfigError(const std::string& text, const Expected& want) {
  TempFile f(text);
  try {
    auto m = loadManipulator(f.path());
    ADD_FAILURE() << "loaded without error; expected an error at " << want.path;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), f.path());
    EXPECT_EQ(e.path(), want.path) << "reason: " << e.reason();
    for (const auto& w : want.reasonWords)
      EXPECT_TRUE(contains(e.reason(), w)) << "'" << w << "' not in: " << e.reason();
    // The message shown to a person carries all three.
    const std::string what = e.what();
    EXPECT_NE(what.find(f.path()), std::string::npos) << what;
    EXPECT_NE(what.find(e.reason()), std::string::npos) << what;
  }
}

TEST(ConfigErrors, BaseDescriptionIsValid) {
  // Every error case below is one edit away from this file, so it must load.
  TempFile f(kValid);
  auto m = loadManipulator(f.path());
  ASSERT_TRUE(m);
  EXPECT_EQ(m->name(), "test-sers");
  EXPECT_EQ(m->virtualDof(), 8);
  EXPECT_EQ(m->realDof(), 8);
}

TEST(ConfigErrors, SyntaxErrorNamesLineAndColumn) {
  // The stray '@' is on line 3 (the "version" line), column 14: two spaces, "version" in
  // quotes (9), a colon and a space put it at 2 + 9 + 1 + 1 + 1 = 14.
  const std::string text = edited("\"version\": 1,", "\"version\": @1,");
  expectConfigError(text, {"", {"syntax", "line 3", "column 14"}});
}

TEST(ConfigErrors, SyntaxErrorOnALaterLine) {
  // A missing comma between two elements: the parser meets '{' of the static link H1 at line
  // 9, column 5, where it expects ',' or ']'.
  const std::string text = edited("\"max\": 90}},\n", "\"max\": 90}}\n");
  expectConfigError(text, {"", {"syntax", "line 9", "column 5"}});
}

TEST(ConfigErrors, TruncatedFile) {
  const std::string text = kValid.substr(0, kValid.find("\"chain\""));
  expectConfigError(text, {"", {"syntax"}});
}

TEST(ConfigErrors, MissingField) {
  expectConfigError(edited("\"L0\": 36.0, ", ""), {"/chain/3/L0", {"missing"}});
  expectConfigError(edited("\"name\": \"test-sers\",", ""), {"/name", {"missing"}});
  expectConfigError(edited("\"limits\": {\"min\": 1, \"max\": 90}", "\"limits\": {\"min\": 1}"),
                    {"/chain/1/limits/max", {"missing"}});
}

TEST(ConfigErrors, WrongType) {
  expectConfigError(edited("\"L\": 34.0", "\"L\": \"34.0\""), {"/chain/3/L", {"number", "string"}});
  expectConfigError(
      edited("\"units\": {\"length\": \"in\", \"angle\": \"deg\"}", "\"units\": \"in\""),
      {"/units", {"object", "string"}});
  expectConfigError(edited("\"xyz\": [64.0, 0, 0]", "\"xyz\": [64.0, \"0\", 0]"),
                    {"/chain/2/xyz/1", {"number"}});
  expectConfigError(edited("\"version\": 1", "\"version\": \"1\""), {"/version", {"integer"}});
}

TEST(ConfigErrors, NegativeLength) {
  expectConfigError(edited("\"L0\": 36.0", "\"L0\": -36.0"), {"/chain/3/L0", {"positive", "-36"}});
  expectConfigError(edited("\"S\": 3.70", "\"S\": -3.70"), {"/chain/5/S", {"negative", "-3.7"}});
  expectConfigError(edited("\"L_MAX\": 39.3", "\"L_MAX\": -39.3"),
                    {"/chain/5/L_MAX", {"positive"}});
}

TEST(ConfigErrors, UnassemblableGeometry) {
  // Longerons of 17 cannot reach a mid node over a base side of 36 (they need more than 18).
  expectConfigError(edited("\"L\": 34.0", "\"L\": 17.0"), {"/chain/3/L", {"cannot reach"}});
  // Longerons of 25 reach at L_MIN = 39 but not at L_MAX = 55.5: with Rb = 36/sqrt(3) and
  // Rm = 55.5/sqrt(3), Rb^2 + Rm^2 - Rb Rm = 792.75 > 25^2, so the straight module's height
  // has no real value.
  expectConfigError(edited("\"L\": 34.0", "\"L\": 25.0"),
                    {"/chain/3/L_MAX", {"cannot be assembled"}});
}

TEST(ConfigErrors, InvertedLimits) {
  expectConfigError(edited("\"L_MIN\": 39.0, \"L_MAX\": 55.5", "\"L_MIN\": 55.5, \"L_MAX\": 39.0"),
                    {"/chain/3/L_MIN", {"inverted"}});
  expectConfigError(
      edited("\"limits\": {\"min\": 1, \"max\": 90}", "\"limits\": {\"min\": 90, \"max\": 1}"),
      {"/chain/1/limits", {"inverted"}});
}

TEST(ConfigErrors, UnknownField) {
  expectConfigError(edited("\"L_MAX\": 55.5}", "\"L_MAX\": 55.5, \"L_MAXX\": 60}"),
                    {"/chain/3/L_MAXX", {"unknown field"}});
  expectConfigError(edited("\"version\": 1,", "\"version\": 1, \"colour\": \"red\","),
                    {"/colour", {"unknown field"}});
  expectConfigError(
      edited("\"type\": \"static\", \"name\": \"H1\"", "\"type\": \"girder\", \"name\": \"H1\""),
      {"/chain/2/type", {"unknown element type"}});
}

TEST(ConfigErrors, BadChainOrTask) {
  expectConfigError(edited("\"name\": \"H2\"", "\"name\": \"H1\""),
                    {"/chain/4/name", {"duplicate", "H1"}});
  const std::string chain = kValid.substr(kValid.find("\"chain\": ["),
                                          kValid.find("\"tool\"") - kValid.find("\"chain\": ["));
  expectConfigError(edited(chain, "\"chain\": [],\n  "), {"/chain", {"no elements"}});
  expectConfigError(edited("\"wy\", \"wz\"]", "\"wy\", \"spin\"]"),
                    {"/tool/controlled/4", {"unknown component", "spin"}});
  expectConfigError(edited("\"wy\", \"wz\"]", "\"wy\", \"vx\"]"),
                    {"/tool/controlled/4", {"twice"}});
}

TEST(ConfigErrors, WrongVersion) {
  expectConfigError(edited("\"version\": 1", "\"version\": 2"),
                    {"/version", {"unsupported version 2"}});
  expectConfigError(edited("\"format\": \"vgt-manipulator\"", "\"format\": \"urdf\""),
                    {"/format", {"vgt-manipulator"}});
}

TEST(ConfigErrors, StartOutsideLimits) {
  // Batten L11 = 60 is beyond module 1's L_MAX = 55.5.
  expectConfigError(edited("[0, 1, 45, 45, 45,", "[0, 1, 60, 45, 45,"),
                    {"/start/real/2", {"outside", "L11"}});
  // theta2 = 0 deg is below its 1 deg minimum (Sec. 3.3).
  expectConfigError(edited("[0, 1, 45, 45, 45,", "[0, 0, 45, 45, 45,"),
                    {"/start/real/1", {"outside", "theta2"}});
  expectConfigError(edited("[0, 1, 45, 45, 45,", "[0, 1, 45, 45,"),
                    {"/start/real", {"expected 8"}});
}

TEST(ConfigErrors, StartThatCannotBeAssembled) {
  // Inside the planar module's limits [8, 18] but not a truss: with |AB| = 10, L2 = 8 and the
  // diagonal L3 = 18 make the triangle A-B-D flat.
  const std::string text = R"({"format": "vgt-manipulator", "version": 1, "name": "flat",
    "chain": [{"type": "planar_truss", "name": "module1", "L0": 10.0, "L_MIN": 8.0, "L_MAX": 18.0}],
    "tool": {"controlled": ["vx", "vy", "wz"]},
    "start": {"real": [12, 8, 18]}})";
  expectConfigError(text, {"/start/real", {"module1", "cannot be assembled"}});
}

TEST(ConfigErrors, MissingFileNamesTheFile) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "vgt_test_config_no_such_file.json").string();
  try {
    auto m = loadManipulator(path);
    ADD_FAILURE() << "a missing file loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_TRUE(contains(e.reason(), "cannot open")) << e.reason();
  }
}

TEST(Config, AllBuiltInsLoad) {
  // The four built-in descriptions, with their joint counts: 2 serial joints + 2
  // modules of 3; 2 modules; 4 planar modules; 10 modules.
  struct Want {
    const char* name;
    int dof;
  };
  const Want want[] = {
      {"sers-8dof", 8}, {"sers-6dof", 6}, {"planar-12dof", 12}, {"hyper-30dof", 30}};
  auto names = builtinConfigNames();
  std::sort(names.begin(), names.end());
  std::vector<std::string> expected;
  for (const auto& w : want) expected.emplace_back(w.name);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(names, expected);
  for (const auto& w : want) {
    SCOPED_TRACE(w.name);
    std::unique_ptr<Manipulator> m;
    ASSERT_NO_THROW(m = loadManipulator(w.name));
    EXPECT_EQ(m->name(), w.name);
    EXPECT_EQ(m->virtualDof(), w.dof);
    EXPECT_EQ(m->realDof(), w.dof);
    ASSERT_TRUE(m->startReal.has_value());
    JointVector phi;
    EXPECT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
  }
}

TEST(Config, SersTaskLeavesRotationAboutXpUncontrolled) {
  // Eq. 6: (vx, vy, vz, wy, wz) in {P}.
  auto m = loadManipulator("sers-8dof");
  const TaskSelection t = m->task();
  EXPECT_EQ(t.count(), 5);
  EXPECT_FALSE(t.controls(TaskComponent::Wx));
  for (auto c : {TaskComponent::Vx, TaskComponent::Vy, TaskComponent::Vz, TaskComponent::Wy,
                 TaskComponent::Wz})
    EXPECT_TRUE(t.controls(c));
}

TEST(Config, FilePathLoads) {
  TempFile f(edited("\"name\": \"test-sers\"", "\"name\": \"from-a-file\""));
  auto m = loadManipulator(f.path());
  ASSERT_TRUE(m);
  EXPECT_EQ(m->name(), "from-a-file");
  // The start of Sec. 4.1, degrees in the file, radians inside.
  ASSERT_TRUE(m->startReal.has_value());
  EXPECT_NEAR((*m->startReal)[1], 1.0 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ((*m->startReal)[5], 34.62);
  // Revolute limits are degrees in the file, as the spec asks of anything a person types.
  EXPECT_NEAR(m->realMin()[1], 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_NEAR(m->realMax()[1], 3.14159265358979323846 / 2.0, 1e-15);
  EXPECT_DOUBLE_EQ(m->realMin()[2], 39.0);
  EXPECT_DOUBLE_EQ(m->realMax()[7], 39.3);
}

}  // namespace

// The "rpy" the files write and the readouts show: the inverse of xyzRpyTransform, with
// pitch in [-90, 90] deg.
TEST(Rpy, RoundTripsThroughTheTransformOfTheFiles) {
  EXPECT_LT((vgt::rpyFromRotation(vgt::xyzRpyTransform({0, 0, 0}, {0.3, -1.2, 2.9}).linear()) -
             Eigen::Vector3d(0.3, -1.2, 2.9))
                .norm(),
            1e-12);
  // The SERS tool at the Sec. 4.1 start: roll 90, pitch -1, yaw 0 reads as that, not as the
  // equivalent (-90, -179, 180).
  const Eigen::Vector3d start(vgt::degToRad(90), vgt::degToRad(-1), 0.0);
  EXPECT_LT(
      (vgt::rpyFromRotation(vgt::xyzRpyTransform({218.7, 0, 3.8}, start).linear()) - start).norm(),
      1e-12);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d a =
        Eigen::Vector3d::Random().cwiseProduct(Eigen::Vector3d(3.1, 1.55, 3.1));
    const Eigen::Matrix3d r = vgt::xyzRpyTransform({0, 0, 0}, a).linear();
    EXPECT_LT((vgt::xyzRpyTransform({0, 0, 0}, vgt::rpyFromRotation(r)).linear() - r).norm(),
              1e-12);
    EXPECT_LT((vgt::rpyFromRotation(r) - a).norm(), 1e-9);
  }
}

// ---- bounded reads, number overflow, versions and plausible magnitudes ----------------------

TEST(ConfigErrors, NumberOverflowNamesTheField) {
  // nlohmann-json refuses 1e999 with its own out_of_range exception; the reader names the file,
  // the field and the reason instead.
  expectConfigError(edited("\"L0\": 36.0", "\"L0\": 1e999"),
                    {"/chain/3/L0", {"out of range", "line 10"}});
  expectConfigError(edited("\"xyz\": [64.0, 0, 0]", "\"xyz\": [64.0, -1e400, 0]"),
                    {"/chain/2/xyz/1", {"out of range"}});
}

TEST(ConfigErrors, VersionIsComparedAsWritten) {
  // 4294967297 = 2^32 + 1 would read as 1 through a conversion to a 32-bit int.
  expectConfigError(edited("\"version\": 1", "\"version\": 4294967297"),
                    {"/version", {"unsupported version 4294967297"}});
  expectConfigError(edited("\"version\": 1", "\"version\": 18446744073709551617"),
                    {"/version", {"expected an integer"}});
  expectConfigError(edited("\"version\": 1", "\"version\": -4294967295"),
                    {"/version", {"unsupported version -4294967295"}});
  expectConfigError(edited("\"version\": 1", "\"version\": 1.0"),
                    {"/version", {"expected an integer"}});
}

TEST(ConfigErrors, AnglesWithinOneTurn) {
  expectConfigError(edited("\"min\": -180, \"max\": 180", "\"min\": -1e300, \"max\": 1e300"),
                    {"/chain/0/limits/min", {"[-360, 360] deg", "-1e+300"}});
  expectConfigError(edited("\"min\": -180, \"max\": 180", "\"min\": -180, \"max\": 361"),
                    {"/chain/0/limits/max", {"[-360, 360]"}});
  expectConfigError(edited("\"dh\": {\"alpha\": 90,", "\"dh\": {\"alpha\": 720,"),
                    {"/chain/1/dh/alpha", {"[-360, 360]"}});
  expectConfigError(edited("\"rpy\": [0, 0, 0]", "\"rpy\": [0, 1e5, 0]"),
                    {"/tool/rpy/1", {"[-360, 360]"}});
}

TEST(ConfigErrors, LimitsMustLeaveARange) {
  expectConfigError(edited("\"min\": 1, \"max\": 90", "\"min\": 45, \"max\": 45"),
                    {"/chain/1/limits", {"min < max"}});
  expectConfigError(edited("\"L_MIN\": 39.0, \"L_MAX\": 55.5", "\"L_MIN\": 55.5, \"L_MAX\": 55.5"),
                    {"/chain/3/L_MIN", {"empty"}});
}

TEST(ConfigErrors, LengthsAndOffsetsOfAPlausibleMagnitude) {
  expectConfigError(edited("\"tool\": {\"xyz\": [0, 0, 0]", "\"tool\": {\"xyz\": [1e308, 0, 0]"),
                    {"/tool/xyz/0", {"[-10000, 10000] in"}});
  expectConfigError(edited("\"xyz\": [64.0, 0, 0]", "\"xyz\": [64.0, 0, 2e4]"),
                    {"/chain/2/xyz/2", {"[-10000, 10000]"}});
  expectConfigError(edited("\"dh\": {\"alpha\": 0, \"a\": 0, \"d\": 0}",
                           "\"dh\": {\"alpha\": 0, \"a\": 0, \"d\": 1e9}"),
                    {"/chain/0/dh/d", {"[-10000, 10000]"}});
  expectConfigError(edited("\"L0\": 36.0", "\"L0\": 36e6"),
                    {"/chain/3/L0", {"must not exceed 10000"}});
  expectConfigError(edited("\"S\": 4.75", "\"S\": 4.75e5"),
                    {"/chain/3/S", {"must not exceed 10000"}});
}

namespace {
// Runs `load` with an alarm: a reader that blocks (a FIFO without a writer) or reads without
// end fails the test instead of hanging it.
std::string boundedLoadError(const std::string& path) {
  ::alarm(10);
  std::string reason = "loaded";
  try {
    auto m = loadManipulator(path);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    reason = e.reason();
  }
  ::alarm(0);
  return reason;
}
}  // namespace

TEST(ConfigErrors, OnlyARegularFileIsRead) {
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("vgt_test_fifo_" + std::to_string(::getpid())))
          .string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(boundedLoadError(fifo), "not a regular file (a FIFO)");
  std::filesystem::remove(fifo);
  EXPECT_EQ(boundedLoadError("/dev/zero"), "not a regular file (a character device)");
  EXPECT_EQ(boundedLoadError(std::filesystem::temp_directory_path().string()),
            "not a regular file (a directory)");
}

TEST(ConfigErrors, FileLargerThanTheCapIsRefusedUnread) {
  TempFile f("");
  std::filesystem::resize_file(f.path(), kMaxInputFileBytes + 1);  // sparse: costs no disk
  EXPECT_EQ(boundedLoadError(f.path()), "larger than the 4194304-byte limit");
  std::filesystem::resize_file(f.path(), kMaxInputFileBytes);
  // At the cap it is read (and then refused as JSON: it is all zero bytes).
  EXPECT_NE(boundedLoadError(f.path()).find("JSON syntax error"), std::string::npos);
}

TEST(ConfigErrors, ReadErrorIsReported) {
  // /proc/self/mem is a regular file whose first page is unmapped: read(2) fails with EIO.
  const InputFile f = readInputFile("/proc/self/mem");
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.error, "read error: Input/output error");
  EXPECT_TRUE(f.text.empty());
}
