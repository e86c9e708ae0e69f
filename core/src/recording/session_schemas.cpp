// The JSON Schemas of a session recording's channels (docs/recording.md, "Channels"): what
// encodeJoints() and the other encoders of session_codec.cpp write, field for field. The pose
// follows Foxglove's foxglove.PoseInFrame (position, and orientation as a quaternion x, y, z, w),
// so that Foxglove shows {P} as it is; its lengths are the core's inches.
#include "session_codec.hpp"

namespace vgt::recording {

namespace {

// clang-format off
constexpr const char* kJointsSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "vgt.Joints",
 "description": "One control cycle's joints: the virtual joints Phi and the real joints L, commanded and measured, in the order of the channel metadata's virtual_names and real_names",
 "type": "object",
 "properties": {
  "cycle": {
   "type": "integer",
   "description": "the runtime's cycle number"
  },
  "time": {
   "type": "number",
   "description": "s, the runtime's clock"
  },
  "phi": {
   "type": "array",
   "items": {
    "type": [
     "number",
     "null"
    ]
   },
   "description": "virtual joints Phi, in or rad"
  },
  "real_commanded": {
   "type": "array",
   "items": {
    "type": [
     "number",
     "null"
    ]
   },
   "description": "real joints L last commanded, in or rad"
  },
  "real_measured": {
   "type": "array",
   "items": {
    "type": [
     "number",
     "null"
    ]
   },
   "description": "real joints L last measured (the last valid sample), in or rad"
  }
 },
 "required": [
  "cycle",
  "time",
  "phi",
  "real_commanded",
  "real_measured"
 ]
})json";

constexpr const char* kPoseSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "foxglove.PoseInFrame",
 "description": "The pose of {P} in {B} from Phi, per cycle (Foxglove's PoseInFrame; lengths in in)",
 "type": "object",
 "properties": {
  "timestamp": {
   "type": "object",
   "properties": {
    "sec": {
     "type": "integer",
     "minimum": 0
    },
    "nsec": {
     "type": "integer",
     "minimum": 0
    }
   },
   "required": [
    "sec",
    "nsec"
   ]
  },
  "frame_id": {
   "type": "string",
   "description": "B: the base frame {B}"
  },
  "pose": {
   "type": "object",
   "properties": {
    "position": {
     "type": "object",
     "properties": {
      "x": {
       "type": "number"
      },
      "y": {
       "type": "number"
      },
      "z": {
       "type": "number"
      }
     },
     "required": [
      "x",
      "y",
      "z"
     ],
     "description": "in"
    },
    "orientation": {
     "type": "object",
     "properties": {
      "x": {
       "type": "number"
      },
      "y": {
       "type": "number"
      },
      "z": {
       "type": "number"
      },
      "w": {
       "type": "number"
      }
     },
     "required": [
      "x",
      "y",
      "z",
      "w"
     ],
     "description": "unit quaternion"
    }
   },
   "required": [
    "position",
    "orientation"
   ]
  },
  "cycle": {
   "type": "integer"
  }
 },
 "required": [
  "timestamp",
  "frame_id",
  "pose",
  "cycle"
 ]
})json";

constexpr const char* kStatusSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "vgt.Status",
 "description": "One control cycle's status of the runtime and the controller",
 "type": "object",
 "properties": {
  "cycle": {
   "type": "integer"
  },
  "time": {
   "type": "number",
   "description": "s"
  },
  "mode": {
   "type": "string",
   "enum": [
    "Disabled",
    "Enabled",
    "Jogging",
    "MovingToTarget",
    "PlayingProgram",
    "Fault"
   ]
  },
  "fault": {
   "type": "object",
   "properties": {
    "kind": {
     "type": "string"
    },
    "text": {
     "type": "string"
    }
   },
   "required": [
    "kind",
    "text"
   ]
  },
  "estop": {
   "type": "boolean"
  },
  "connected": {
   "type": "boolean"
  },
  "backend_state": {
   "type": "string",
   "enum": [
    "disconnected",
    "connecting",
    "ready",
    "fault"
   ]
  },
  "paused": {
   "type": "boolean"
  },
  "jog_active": {
   "type": "boolean"
  },
  "sigma_min": {
   "type": [
    "number",
    "null"
   ],
   "description": "smallest singular value of the task Jacobian (null: unknown)"
  },
  "condition_number": {
   "type": [
    "number",
    "null"
   ]
  },
  "singular": {
   "type": "boolean",
   "description": "damping on near a singularity"
  },
  "unfollowable": {
   "type": "array",
   "items": {
    "type": [
     "number",
     "null"
    ]
   },
   "minItems": 6,
   "maxItems": 6,
   "description": "the part of a Cartesian command the task cannot follow, in {F}: vx, vy, vz (in/s), wx, wy, wz (rad/s)"
  },
  "limit": {
   "type": "object",
   "properties": {
    "joint": {
     "type": "integer",
     "description": "real joint holding the step at its limit, or -1"
    },
    "at_max": {
     "type": "boolean"
    }
   },
   "required": [
    "joint",
    "at_max"
   ]
  },
  "clearance": {
   "type": "object",
   "properties": {
    "distance": {
     "type": [
      "number",
      "null"
     ],
     "description": "in: the nearest member-obstacle pair at the last command (null: no cell)"
    },
    "member": {
     "type": "integer"
    },
    "obstacle": {
     "type": "integer"
    },
    "binding_member": {
     "type": "integer",
     "description": "the member at the clearance that bound this step, or -1"
    },
    "binding_obstacle": {
     "type": "integer"
    }
   },
   "required": [
    "distance",
    "member",
    "obstacle",
    "binding_member",
    "binding_obstacle"
   ]
  },
  "speed_override": {
   "type": "number",
   "description": "fraction"
  },
  "recovery_joint": {
   "type": "integer"
  },
  "recoverable_joint": {
   "type": "integer"
  },
  "program": {
   "type": "object",
   "properties": {
    "index": {
     "type": "integer"
    },
    "size": {
     "type": "integer"
    },
    "dwelling": {
     "type": "boolean"
    }
   },
   "required": [
    "index",
    "size",
    "dwelling"
   ]
  },
  "overruns": {
   "type": "integer"
  },
  "cycle_period": {
   "type": "number",
   "description": "s since the previous cycle's start"
  },
  "cycle_work": {
   "type": "number",
   "description": "s of the loop's own work in this cycle"
  }
 },
 "required": [
  "cycle",
  "time",
  "mode",
  "fault",
  "estop",
  "connected",
  "backend_state",
  "paused",
  "jog_active",
  "sigma_min",
  "condition_number",
  "singular",
  "unfollowable",
  "limit",
  "clearance",
  "speed_override",
  "recovery_joint",
  "recoverable_joint",
  "program",
  "overruns",
  "cycle_period",
  "cycle_work"
 ]
})json";

constexpr const char* kCommandSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "vgt.Command",
 "description": "An operator's command, as the loop picked it up from its mailbox or as the console noted it; besides these fields, the kind's own",
 "type": "object",
 "properties": {
  "time": {
   "type": "number",
   "description": "s, the runtime's clock"
  },
  "cycle": {
   "type": "integer"
  },
  "kind": {
   "type": "string",
   "description": "jog_cartesian, jog_virtual, jog_real, move_to, play_program, enable, disable, reset, stop, estop, speed_override, recover, cell; noted by the console: acknowledge, limit_mode, null_space, jog_frame, clearance, set_cell"
  },
  "summary": {
   "type": "string",
   "description": "for people"
  },
  "frame": {
   "type": "string",
   "enum": [
    "base",
    "tool",
    "user"
   ]
  },
  "twist": {
   "type": "array",
   "items": {
    "type": [
     "number",
     "null"
    ]
   },
   "description": "vx, vy, vz (in/s), wx, wy, wz (rad/s) in the frame"
  },
  "joint": {
   "type": "integer"
  },
  "rate": {
   "type": [
    "number",
    "null"
   ],
   "description": "in/s or rad/s"
  },
  "target": {
   "type": "object"
  },
  "program": {
   "type": "object"
  },
  "fraction": {
   "type": "number"
  },
  "obstacles": {
   "type": "integer"
  },
  "clearance": {
   "type": "number",
   "description": "in"
  }
 },
 "required": [
  "time",
  "cycle",
  "kind",
  "summary"
 ]
})json";

constexpr const char* kEventSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "vgt.Event",
 "description": "An event or fault of the runtime",
 "type": "object",
 "properties": {
  "time": {
   "type": "number",
   "description": "s, the runtime's clock"
  },
  "cycle": {
   "type": "integer"
  },
  "severity": {
   "type": "string",
   "enum": [
    "info",
    "warning",
    "error"
   ]
  },
  "kind": {
   "type": "string",
   "enum": [
    "mode",
    "limit",
    "singularity",
    "fault",
    "deadman",
    "program",
    "connection",
    "refused",
    "recording"
   ]
  },
  "text": {
   "type": "string"
  }
 },
 "required": [
  "time",
  "cycle",
  "severity",
  "kind",
  "text"
 ]
})json";

constexpr const char* kLoopSchema = R"json({
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "vgt.LoopStatistics",
 "description": "The control loop's statistics since the runtime started, once a second",
 "type": "object",
 "properties": {
  "time": {
   "type": "number",
   "description": "s"
  },
  "cycle": {
   "type": "integer"
  },
  "nominal_period": {
   "type": "number",
   "description": "s"
  },
  "cycles": {
   "type": "integer"
  },
  "overruns": {
   "type": "integer"
  },
  "period_p50": {
   "type": "number",
   "description": "s"
  },
  "period_p99": {
   "type": "number",
   "description": "s"
  },
  "period_max": {
   "type": "number",
   "description": "s"
  },
  "exec_p50": {
   "type": "number",
   "description": "s"
  },
  "exec_p99": {
   "type": "number",
   "description": "s"
  },
  "exec_max": {
   "type": "number",
   "description": "s"
  },
  "dropped_events": {
   "type": "integer"
  },
  "dropped_records": {
   "type": "integer"
  }
 },
 "required": [
  "time",
  "cycle",
  "nominal_period",
  "cycles",
  "overruns",
  "period_p50",
  "period_p99",
  "period_max",
  "exec_p50",
  "exec_p99",
  "exec_max",
  "dropped_events",
  "dropped_records"
 ]
})json";

// clang-format on

}  // namespace

const ChannelSpec kJointsChannel{topics::kJoints, "vgt.Joints", kJointsSchema};
const ChannelSpec kPoseChannel{topics::kPose, "foxglove.PoseInFrame", kPoseSchema};
const ChannelSpec kStatusChannel{topics::kStatus, "vgt.Status", kStatusSchema};
const ChannelSpec kCommandsChannel{topics::kCommands, "vgt.Command", kCommandSchema};
const ChannelSpec kEventsChannel{topics::kEvents, "vgt.Event", kEventSchema};
const ChannelSpec kLoopChannel{topics::kLoop, "vgt.LoopStatistics", kLoopSchema};

}  // namespace vgt::recording
