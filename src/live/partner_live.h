// `choreo live --model DUET --input-osc PORT --partner`: a duet partner model (models/
// partner_model.h) answering a performer frame by frame. On a steady clock (frame_clock.h) the
// model steps at its own fps on the newest pose that has arrived (live_input.h) — causal: it
// never sees a pose before it arrives — and the partner's frame is sent as one OSC bundle per
// tick in the chosen layout; a stream faster than the model's fps blends the last two partner
// frames (up to one model frame behind). Before the first pose nothing is sent.
//
//   PartnerLive live(model, input, parse_osc_endpoint("127.0.0.1:9000", "--osc-out"), options);
//   live.start();  ...  live.stop();  live.stats().max_step_ms;
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "duet/duet_take.h"
#include "live/live_input.h"
#include "live/osc_layouts.h"
#include "live/osc_socket.h"
#include "models/partner_model.h"

namespace choreo {

struct PartnerLiveOptions {
  OscLayout layout = OscLayout::AiToolbox;
  ReceiverConvention convention = default_convention(OscLayout::AiToolbox);
  double fps = 0;                         // bundles per second; 0 = the model's fps
  DuetRole performer = DuetRole::Lead;    // the role the performer dances; the model makes the other
  std::string actor = "choreo";
  std::function<void(const std::string&)> log;
};

struct PartnerLiveStats {
  int64_t frames_sent = 0, dropped = 0, send_errors = 0;
  int64_t partner_frames = 0;  // model steps
  int64_t waiting = 0;         // ticks before the first pose arrived (nothing sent)
  double mean_step_ms = 0, max_step_ms = 0;  // one model step: features, network, placement
  std::string last_error;
};

class PartnerLive {
 public:
  // `model` must outlive the stream; `input` decodes the performer's poses for the model's
  // `performer` role (its shape: PartnerMeta::shape).
  PartnerLive(const PartnerModel& model, std::shared_ptr<LiveInput> input, const OscEndpoint& out,
              PartnerLiveOptions options);
  ~PartnerLive();
  void start();
  void stop();
  PartnerLiveStats stats() const;
  double fps() const { return fps_; }

 private:
  void loop();
  const PartnerModel& model_;
  std::shared_ptr<LiveInput> input_;
  OscSender sender_;
  PartnerLiveOptions options_;
  double fps_ = 0;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  PartnerLiveStats stats_;
};

}  // namespace choreo
