// The console's settings over a replay, from hand-written recorded commands (the fields as
// docs/recording.md gives them): each setting from its command's time on, unknown commands
// and bad fields ignored.
#include "vgt/widgets/replay_settings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

namespace vgt::gui {
namespace {

RecordedCommand command(double t, const char* kind, const char* json) {
  RecordedCommand c;
  c.time = t;
  c.kind = kind;
  c.json = json;
  return c;
}

TEST(ReplaySettings, EachSettingHoldsFromItsCommandsTime) {
  ReplaySettings initial;
  initial.clearance = 2.0;
  const ReplaySettingsTrack track(
      {command(1.0, "limit_mode", R"({"kind": "limit_mode", "mode": "scale"})"),
       command(2.0, "null_space", R"({"objective": "manip", "gain": 0.25})"),
       command(3.0, "jog_frame", R"({"frame": "tool"})"),
       command(4.0, "jog_frame", R"({"frame": "fixture"})"),
       // A user frame's pose comes with its Cartesian jogs: 90 deg about z, at (1, 2, 3).
       command(4.5, "jog_cartesian",
               R"({"frame": "user", "frame_pose": {"position": {"x": 1, "y": 2, "z": 3},
                   "orientation": {"x": 0, "y": 0, "z": 0.7071067811865476,
                                   "w": 0.7071067811865476}}})"),
       command(5.0, "clearance", R"({"clearance": 3.5})"),
       // The runtime's command for an empty cell: its clearance says nothing.
       command(6.0, "cell", R"({"obstacles": 0, "clearance": 0})"),
       command(7.0, "cell", R"({"obstacles": 2, "clearance": 1.25})"),
       command(8.0, "limit_mode", R"({"mode": "sideways"})"),
       command(9.0, "clearance", R"({"clearance": -1})"), command(9.5, "enable", R"({})")},
      initial);
  EXPECT_EQ(track.changes(), 7u);
  EXPECT_EQ(track.at(0.5).limitMode, LimitMode::Stop);
  EXPECT_EQ(track.at(0.5).clearance, 2.0);
  // The console's note holds from just after its time: the cycle at 1.0 was shown before it.
  EXPECT_EQ(track.at(1.0).limitMode, LimitMode::Stop);
  EXPECT_EQ(track.at(1.0 + 1e-9).limitMode, LimitMode::Scale);
  EXPECT_EQ(track.at(1.5).nullSpace, NullSpaceObjective::None);
  EXPECT_EQ(track.at(2.5).nullSpace, NullSpaceObjective::Manipulability);
  EXPECT_EQ(track.at(2.5).nullSpaceGain, 0.25);
  EXPECT_EQ(track.at(3.5).frame.kind, ControlFrame::Kind::Tool);
  EXPECT_EQ(track.at(3.5).frameName, "tool");
  EXPECT_EQ(track.at(4.2).frameName, "fixture");
  EXPECT_EQ(track.at(4.2).frame.kind, ControlFrame::Kind::User);
  // The runtime's command holds in the cycle of its time.
  EXPECT_EQ(track.at(4.5).frame.pose.translation().x(), 1.0);
  const Pose user = track.at(4.6).frame.pose;
  EXPECT_TRUE(user.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(user.linear().col(0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_EQ(track.at(4.6).frameName, "fixture");
  EXPECT_EQ(track.at(5.5).clearance, 3.5);
  EXPECT_EQ(track.at(6.5).clearance, 3.5);
  EXPECT_EQ(track.at(7.5).clearance, 1.25);
  EXPECT_EQ(track.at(9.9).limitMode, LimitMode::Scale);
  EXPECT_EQ(track.at(9.9).clearance, 1.25);
  EXPECT_EQ(track.at(9.9).nullSpace, NullSpaceObjective::Manipulability);
}

TEST(ReplaySettings, ACellSetDuringTheSessionHoldsFromJustAfterItsNote) {
  const char* cell = R"({"source": "pipes.json", "obstacles": 2, "cell": {
      "format": "vgt-obstacles", "version": 1, "units": {"length": "in", "angle": "deg"},
      "obstacles": [{"type": "sphere", "name": "tank", "centre": [40, 0, 60], "radius": 8},
                    {"type": "capsule", "a": [-20, -20, 0], "b": [-20, -20, 80], "radius": 3}]}})";
  const ReplaySettingsTrack track(
      {command(1.0, "set_cell", cell),
       // A console that noted only the count: nothing to draw, the cell before stays.
       command(2.0, "set_cell", R"({"source": "old.json", "obstacles": 3})"),
       // A cell that does not parse (a radius below zero) changes nothing either.
       command(3.0, "set_cell", R"({"source": "bad.json", "obstacles": 1, "cell": {
           "format": "vgt-obstacles", "version": 1,
           "obstacles": [{"type": "sphere", "centre": [0, 0, 0], "radius": -1}]}})"),
       command(4.0, "set_cell", R"({"source": "", "obstacles": 0, "cell": {
           "format": "vgt-obstacles", "version": 1, "obstacles": []}})")},
      {});
  EXPECT_EQ(track.changes(), 2u);
  EXPECT_EQ(track.at(1.0).cell, nullptr);  // the recording's own cell until just after 1.0
  const auto* set = track.at(1.5).cell.get();
  ASSERT_NE(set, nullptr);
  ASSERT_EQ(set->obstacles.size(), 2u);
  EXPECT_EQ(set->names, (std::vector<std::string>{"tank", "obstacle 2"}));
  const auto& sphere = std::get<SphereObstacle>(set->obstacles[0]);
  EXPECT_EQ(sphere.centre, Eigen::Vector3d(40, 0, 60));
  EXPECT_EQ(sphere.radius, 8.0);
  const auto& capsule = std::get<CapsuleObstacle>(set->obstacles[1]);
  EXPECT_EQ(capsule.b, Eigen::Vector3d(-20, -20, 80));
  EXPECT_EQ(track.at(1.5).cellSource, "pipes.json");
  EXPECT_EQ(track.at(3.5).cell.get(), set);
  EXPECT_EQ(track.at(3.5).cellSource, "pipes.json");
  ASSERT_NE(track.at(4.5).cell, nullptr);  // an empty cell set by the operator is a cell
  EXPECT_TRUE(track.at(4.5).cell->obstacles.empty());
}

}  // namespace
}  // namespace vgt::gui
