// The OSC address layouts `choreo live` speaks, one bundle per frame (docs/live.md lists every
// address with its argument types and a receiver for each):
//   aitoolbox  ZHdK AI-Toolbox:  /mocap/0/joint/pos_world f×3J, /mocap/0/joint/rot_world f×4J
//              (w, x, y, z; only for models with a skeleton)
//   vmc        Virtual Motion Capture: /VMC/Ext/Root/Pos, one /VMC/Ext/Bone/Pos per joint
//              (name, local position, local rotation x, y, z, w), /VMC/Ext/OK, /VMC/Ext/T
//   ram        RAMDanceToolkit: one /ram/skeleton (actor, J, then name, position and
//              angle-axis rotation per joint, then a timestamp)
#pragma once

#include <string>
#include <vector>

#include "live/live_frame.h"
#include "live/osc_message.h"

namespace choreo {

enum class OscLayout { AiToolbox, Vmc, Ram };

OscLayout parse_osc_layout(const std::string& text);  // throws naming --layout and the choices
const char* to_string(OscLayout layout);

// What each layout's receivers expect: metres, Y up; VMC also left-handed (Unity); RAM
// centimetres (openFrameworks scenes).
ReceiverConvention default_convention(OscLayout layout);

// The messages of one frame. `seconds` is the stream's time (VMC's /VMC/Ext/T, RAM's
// timestamp); `actor` names the performer in RAM's skeleton.
std::vector<OscMessage> layout_messages(OscLayout layout, const LiveBody& body,
                                        const LiveFrame& frame, double seconds,
                                        const std::string& actor = "choreo");

}  // namespace choreo
