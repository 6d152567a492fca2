// The OSC address layouts `choreo live` speaks, one bundle per frame (docs/live.md lists every
// address with its argument types and a receiver for each):
//   aitoolbox  ZHdK AI-Toolbox:  /mocap/0/joint/pos_world f×3J, /mocap/0/joint/rot_world f×4J
//              (w, x, y, z), and the same relative to each joint's parent in
//              /mocap/0/joint/pos_local f×3J and /mocap/0/joint/rot_local f×4J (rotations only
//              for models with a skeleton); centimetres by default, as its tools expect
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

// What each layout's receivers expect: Y up; VMC metres and left-handed (Unity); AI-Toolbox and
// RAM centimetres.
ReceiverConvention default_convention(OscLayout layout);

// The messages of one frame. `seconds` is the stream's time (VMC's /VMC/Ext/T, RAM's
// timestamp); `actor` names the performer in RAM's skeleton.
std::vector<OscMessage> layout_messages(OscLayout layout, const LiveBody& body,
                                        const LiveFrame& frame, double seconds,
                                        const std::string& actor = "choreo");

// The other direction, for a performer's pose stream (`choreo live --input-osc`): the frame in
// one datagram's messages (a bundle, as choreo and VMC senders send a frame), for a body of
// these joints, positions only (the models read no rotations). aitoolbox: the 3J floats of
// /mocap/0/joint/pos_world; vmc: every joint's /VMC/Ext/Bone/Pos by name (other bones are
// skipped), composed through the body's parents into world positions and moved by
// /VMC/Ext/Root/Pos. Returns true with `out` set; false with `error` naming the address and
// what was expected for a bad pose; false with `error` empty when the datagram holds no pose
// of the layout (rotations alone, VMC's status messages).
bool decode_layout_frame(OscLayout layout, const LiveBody& body,
                         const std::vector<OscMessage>& packet, LiveFrame& out,
                         std::string& error);
// aitoolbox or vmc; throws naming the input layout and the choices.
OscLayout parse_input_layout(const std::string& text);

}  // namespace choreo
