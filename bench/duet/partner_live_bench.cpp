// choreo-partner-live-bench: a duet partner answering a held-out lead live, on loopback (not a
// test; figures vary with machine load). The real lead of a duet take is replayed over OSC in
// real time (aitoolbox layout, at --fps); `choreo live`'s partner engine (live/partner_live.h)
// answers at --fps on one core; a receiver thread in this process keeps every partner bundle
// with the lead frame that had been sent when it arrived. Reports bundles, drops, the time one
// partner frame took (mean, p99, max), and where the received follower stood against the real
// follower (placement and facing, frame by frame; beside the real followers of the --others
// couples laid beside the same lead), her distance and coupling beside the real couple's.
// Usage: choreo-partner-live-bench --model M --couple DUET [--others DUET,...] [--fps 60]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "duet/duet_measures.h"
#include "live/generation_threads.h"
#include "live/osc_wire.h"
#include "live/partner_live.h"
#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/resample.h"

using namespace choreo;

int main(int argc, char** argv) {
  std::string model_path, couple_path, others;
  double fps = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--model")) model_path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--couple")) couple_path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--others")) others = argv[i + 1];
    else if (!std::strcmp(argv[i], "--fps")) fps = std::stod(argv[i + 1]);
    else {
      fmt::print(stderr, "choreo-partner-live-bench: unknown flag {}\n", argv[i]);
      return 3;
    }
  }
  if (model_path.empty() || couple_path.empty()) {
    fmt::print(stderr, "usage: choreo-partner-live-bench --model M --couple DUET [--others D1,D2] [--fps 60]\n");
    return 3;
  }
  try {
    set_generation_threads(1);
    const PartnerModel model = PartnerModel::load(model_path);
    const DuetPair real = split_duet(read_motion(couple_path), couple_path);
    const Motion lead = resample(real.lead, float(fps)), follow = resample(real.follow, float(fps));
    // The receiver: every partner bundle, with the lead frame sent last when it arrived.
    std::mutex mutex;
    std::vector<std::pair<int, std::vector<OscMessage>>> got;
    int sent_frame = -1;
    OscReceiver receiver(parse_osc_endpoint("127.0.0.1:0", "bench", "", true), "bench",
                         [&](const std::vector<OscMessage>& packet) {
                           std::lock_guard<std::mutex> lock(mutex);
                           got.emplace_back(sent_frame, packet);
                         },
                         [](const std::string& error) { fmt::print(stderr, "receiver: {}\n", error); });
    auto input = std::make_shared<LiveInput>(parse_osc_endpoint("127.0.0.1:0", "--input-osc", "127.0.0.1", true),
                                             "--input-osc", OscLayout::AiToolbox,
                                             default_convention(OscLayout::AiToolbox), model.meta().lead_shape);
    PartnerLiveOptions o;
    o.fps = fps;
    PartnerLive live(model, input, parse_osc_endpoint("127.0.0.1:" + std::to_string(receiver.port()), "--osc-out"), o);
    live.start();
    OscSender performer(parse_osc_endpoint("127.0.0.1:" + std::to_string(input->port()), "bench"));
    const ReceiverConvention c = default_convention(OscLayout::AiToolbox);
    const LiveBody body = live_body(lead);
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 0; f < lead.frames; ++f) {
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(f / fps));
      std::string error;
      performer.send(encode_bundle(layout_messages(OscLayout::AiToolbox, body, make_live_frame(lead, f, c), f / fps)),
                     error);
      std::lock_guard<std::mutex> lock(mutex);
      sent_frame = f;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    live.stop();
    const PartnerLiveStats s = live.stats();
    // The follower as received: for each lead frame, the last bundle that arrived after it was
    // sent and before the next one.
    const LiveBody her_body = live_body(model.meta().follow_shape);
    Motion her(lead.frames, model.meta().follow_shape.points, float(fps));
    her.names = model.meta().follow_shape.names;
    her.up = lead.up;
    her.unit = lead.unit;
    std::vector<char> have(lead.frames, 0);
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& [frame, packet] : got) {
        if (frame < 0 || frame >= lead.frames) continue;
        LiveFrame lf;
        std::string error;
        if (!decode_layout_frame(OscLayout::AiToolbox, her_body, packet, lf, error)) continue;
        room_positions(lf, c, her, her.at(frame, 0));
        have[frame] = 1;
      }
    }
    int first = 0;
    while (first < lead.frames && !have[first]) ++first;
    for (int f = first + 1; f < lead.frames; ++f)
      if (!have[f]) std::copy_n(her.at(f - 1, 0), size_t(her.points) * 3, her.at(f, 0));
    const Motion l = lead.slice(first, lead.frames), h = her.slice(first, lead.frames),
                 r = follow.slice(first, lead.frames);
    const DuetFrames gen = duet_frames(l, h), truth = duet_frames(l, r);
    const PlacementError e = placement_error(gen, truth);
    PlacementError base;
    int n = 0;
    std::stringstream list(others);
    for (std::string path; std::getline(list, path, ',');) {
      if (path.empty()) continue;
      const DuetPair other = split_duet(read_motion(path), path);
      const PlacementError b = placement_error(duet_frames(resample(other.lead, float(fps)), resample(other.follow, float(fps))), truth);
      base.position += b.position, base.facing_deg += b.facing_deg, ++n;
    }
    const DuetMeasures gm = duet_measures(gen), rm = duet_measures(truth);
    nlohmann::json j = {{"couple", couple_path},
                        {"fps", fps},
                        {"lead_frames_sent", lead.frames},
                        {"bundles_received", got.size()},
                        {"bundles_sent", s.frames_sent},
                        {"dropped", s.dropped},
                        {"partner_frames", s.partner_frames},
                        {"step_ms_mean", s.mean_step_ms},
                        {"step_ms_max", s.max_step_ms},
                        {"placement", e.position},
                        {"facing_deg", e.facing_deg},
                        {"distance", gm.distance},
                        {"distance_real", rm.distance},
                        {"coupling", gm.coupling},
                        {"coupling_real", rm.coupling},
                        {"clash", gm.clash},
                        {"hand_hold", gm.hand_hold ? nlohmann::json(*gm.hand_hold) : nlohmann::json(nullptr)},
                        {"hand_hold_real", rm.hand_hold ? nlohmann::json(*rm.hand_hold) : nlohmann::json(nullptr)}};
    if (n) {
      j["placement_uncoordinated"] = base.position / n;
      j["facing_uncoordinated_deg"] = base.facing_deg / n;
      j["placement_ratio"] = e.position / (base.position / n);
      j["facing_ratio"] = e.facing_deg / (base.facing_deg / n);
    }
    fmt::print("{}\n", j.dump());
    return 0;
  } catch (const Error& e) {
    fmt::print(stderr, "choreo-partner-live-bench: {}\n", e.what());
    return 2;
  }
}
