// `choreo live`'s engine: a generating thread keeps a short queue of frames ahead (live_source.h)
// and a sending thread sends one OSC bundle per frame on a steady clock (frame_clock.h) in the
// chosen layout (osc_layouts.h). Controls may be changed from any thread (the OSC control
// server, the studio): queued frames made with the old controls are dropped and a short chunk
// (one RNN frame, one VAE phrase) is made at once from the frame playing, which shows from the
// next bundle it is ready for (docs/benchmarks.md, "Live").
//
//   LiveStreamOptions o; o.layout = OscLayout::Vmc; o.convention = default_convention(o.layout);
//   LiveStream stream(model, std::nullopt, 0, parse_osc_endpoint("127.0.0.1:39539", "--osc-out"), o);
//   stream.start();  ...  stream.set_sigma(2.0f);  ...  stream.stop();
//
// Between generated frames a stream faster than the model's fps is interpolated; paused, it
// keeps sending the held pose so receivers stay connected.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "edit/foot_lock.h"
#include "export/rig_map.h"
#include "live/live_frame.h"
#include "live/live_input.h"
#include "live/live_source.h"
#include "live/osc_layouts.h"
#include "live/osc_socket.h"

namespace choreo {

// A rig the stream's receivers animate (`--rig`): every generated frame is put on the rig's
// points (rig_map.h), so rotations are relative to the rig's T-pose and joints carry its names;
// with `unity_names`, VRM's humanoid names as Unity spells them (Hips, LeftUpperArm ...), which
// VMC receivers look up.
struct LiveRig {
  RigMap map;
  bool unity_names = false;
};
// The frames of `take` (the model's points) on the rig, in the T-pose read from `reference`
// (the stream's first frames: one rest for the whole stream).
Motion on_live_rig(const LiveRig& rig, const Motion& take, const Motion& reference);

struct LiveStreamOptions {
  OscLayout layout = OscLayout::AiToolbox;
  ReceiverConvention convention = default_convention(OscLayout::AiToolbox);
  double fps = 0;  // bundles per second; 0 = the model's fps
  std::string actor = "choreo";  // RAM's actor name
  std::shared_ptr<const LiveRig> rig;  // null: the model's own joints
  bool clean_feet = false;             // planted feet held (edit/foot_lock.h)
  LiveControls controls;         // at the start
  // A performer's pose stream (live_input.h): respond() continues from it; with `partner` the
  // stream answers it every phrase (LiveSource::phrase_frames), one phrase behind the dancer,
  // where the stream stands.
  std::shared_ptr<LiveInput> input;
  bool partner = false;
  // Where errors and ignored control messages are reported (one line each, no newline);
  // unset: dropped. Called from the stream's threads, at times with its lock held: it must not
  // call back into the stream.
  std::function<void(const std::string&)> log;
};

struct LiveStats {
  int64_t frames_sent = 0;
  int64_t dropped = 0;      // frames the clock skipped because the sender woke up late
  int64_t starved = 0;      // frames that repeated the last pose because generation lagged
  int64_t send_errors = 0;
  int64_t ignored_controls = 0;  // malformed or unknown control messages
  int64_t chunks = 0;            // chunks generated
  int64_t responses = 0;         // answers to the performer (respond() and the partner mode)
  double fps = 0;                // bundles per second over the last second or so
  double stream_fps = 0;         // the clock's rate
  std::string model;             // the model's family, e.g. "rnn"
  // From the last control change to the first bundle whose frame playing was made with it, ms;
  // -1 before any change.
  double control_latency_ms = -1;
  // ... to the first bundle that shows frames made with it: the frame playing, or the next
  // generated frame it is interpolated towards (a stream faster than the model's fps).
  double control_shown_ms = -1;
  std::string last_error;        // "" when none
  LiveControls controls;
};

class LiveStream {
 public:
  // Throws choreo::Error as make_live_source does, and when no socket opens.
  LiveStream(std::shared_ptr<const Model> model, std::optional<Motion> prompt, int prompt_start,
             const OscEndpoint& out, LiveStreamOptions options);
  ~LiveStream();  // stops
  LiveStream(const LiveStream&) = delete;
  LiveStream& operator=(const LiveStream&) = delete;

  void start();  // starts both threads and returns
  void stop();   // stops and joins them; idempotent

  void set_sigma(float sigma);              // outside kSigma: ignored with an error
  void set_temperature(float temperature);  // outside kTemperature: ignored with an error
  void set_seed(uint64_t seed);
  // σ for one body region only (LiveControls::joints; "" or "all": the whole body). A region
  // the model's body lacks is ignored with an error that lists the groups it has.
  void set_joints(const std::string& region);
  void set_paused(bool paused);
  // Loaded by the generating thread; while it loads the old model keeps playing, and a file
  // that does not load is reported (stats().last_error) and changes nothing.
  void set_model(const std::string& path);
  void set_prompt(const std::string& path);  // a take the stream continues from (frame 0 on)
  // Continue from the performer's latest frames (options.input) at once: queued frames are
  // dropped, and the response stands where the performer stands. Without an input it is an
  // ignored control (reported).
  void respond();
  // Reports an error from outside the stream (the control server) like its own.
  void report_error(const std::string& message, bool ignored_control);

  LiveStats stats() const;

 private:
  // What a run of frames shares: the model's names, skeleton, unit and fps (a zero-frame
  // Motion) and the layout's view of them.
  struct Chunk {
    Motion shape;
    LiveBody body;
    int64_t controls_version = 0;  // of the controls it was made with
  };
  struct Queued {
    std::shared_ptr<const Chunk> chunk;
    std::vector<float> room;  // (J, 3) as generated: the context of the next chunk
    LiveFrame frame;          // as sent
  };
  void produce();
  void send_loop();
  bool produce_one(std::unique_lock<std::mutex>& lock, bool cut, int dropped);
  void hold_feet(Motion& chunk, bool cut);  // options_.clean_feet: before the chunk is queued
  bool switch_source(std::unique_lock<std::mutex>& lock);  // true when queued frames were dropped
  bool answer(std::unique_lock<std::mutex>& lock, bool in_place);  // false: reported, or nothing yet
  Motion recent_frames(int count) const;
  int drop_queued();  // how many frames were queued
  void controls_changed();

  OscSender sender_;
  LiveStreamOptions options_;
  std::shared_ptr<const Model> model_;
  std::optional<Motion> prompt_;
  int prompt_start_ = 0;
  std::unique_ptr<LiveSource> source_;  // only the generating thread calls it
  // The first frames made: their pose gives the rig its T-pose (generating thread only).
  std::optional<Motion> rig_reference_;
  // With clean_feet: the feet held frame by frame, for the model whose points these are (null
  // when that model has no legs; generating thread only).
  std::optional<FootLock> foot_lock_;
  std::vector<std::string> foot_lock_names_;
  int context_frames_ = 1;              // source_'s, for the sender (under mutex_)

  mutable std::mutex mutex_;
  std::condition_variable wake_producer_;
  std::condition_variable first_frame_;
  bool stopping_ = false;
  LiveControls controls_;
  int64_t controls_version_ = 0;
  std::chrono::steady_clock::time_point controls_changed_at_{};
  std::optional<std::string> next_model_, next_prompt_;
  bool respond_pending_ = false;
  std::deque<Queued> queued_;
  std::deque<Queued> played_;  // the frame playing (back) and those before: the next context
  LiveStats stats_;
  std::thread producer_, sender_thread_;
};

}  // namespace choreo
