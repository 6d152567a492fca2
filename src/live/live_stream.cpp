#include "live/live_stream.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <utility>

#include "generate/sampling_controls.h"
#include "live/frame_clock.h"
#include "live/osc_wire.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {

namespace {

// Model frames queued ahead (the low water): a fifth of a second. Enough to cover the
// generating thread's stalls on a busy machine; little to drop when a control changes.
int queue_frames(double model_fps) { return std::max(2, int(std::lround(model_fps / 5))); }

// A model's frame rate; files that store none are taken at 30 fps, as the readers do.
double model_fps_of(const Motion& like) { return like.fps > 0 ? like.fps : 30.0; }
// RNN frames per chunk (a VAE makes a phrase): one. A chunk costs only its frames, and a
// control change waits for the chunk being made, so one frame at a time lets it show in the
// next bundle or the one after.
constexpr int kChunk = 1;

}  // namespace

Motion on_live_rig(const LiveRig& rig, const Motion& take, const Motion& reference) {
  Motion m = retarget_to_rig(take, take, rig.map, "the model's frames", &reference);
  if (rig.unity_names)
    for (std::string& n : m.names)
      if (!n.empty()) n[0] = char(std::toupper(static_cast<unsigned char>(n[0])));
  return m;
}

LiveStream::LiveStream(std::shared_ptr<const Model> model, std::optional<Motion> prompt,
                       int prompt_start, const OscEndpoint& out, LiveStreamOptions options)
    : sender_(out),
      options_(std::move(options)),
      model_(std::move(model)),
      prompt_(std::move(prompt)),
      prompt_start_(prompt_start) {
  source_ = make_live_source(model_, prompt_ ? &*prompt_ : nullptr, prompt_start_);
  context_frames_ = source_->context_frames();
  if (options_.fps <= 0) options_.fps = model_fps_of(model_->like());
  if (!(options_.fps <= 1000))
    throw_bad_argument(fmt::format("fps must be in (0, 1000], got {}", options_.fps));
  controls_ = options_.controls;
  stats_.stream_fps = options_.fps;
  stats_.model = to_string(model_->family());
}

LiveStream::~LiveStream() { stop(); }

void LiveStream::start() {
  producer_ = std::thread([this] { produce(); });
  sender_thread_ = std::thread([this] { send_loop(); });
}

void LiveStream::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_producer_.notify_all();
  first_frame_.notify_all();
  if (producer_.joinable()) producer_.join();
  if (sender_thread_.joinable()) sender_thread_.join();
}

void LiveStream::report_error(const std::string& message, bool ignored_control) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.last_error = message;
    if (ignored_control) ++stats_.ignored_controls;
  }
  if (options_.log) options_.log(message);
}

void LiveStream::controls_changed() {
  ++controls_version_;
  controls_changed_at_ = std::chrono::steady_clock::now();
  wake_producer_.notify_all();
}

void LiveStream::set_sigma(float sigma) {
  if (std::optional<std::string> why = control_error(kSigma, sigma)) {
    report_error(fmt::format("/choreo/sigma: {}; ignored", *why), true);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  controls_.sigma = sigma;
  controls_changed();
}

void LiveStream::set_joints(const std::string& region) {
  std::string spec = region == "all" ? "" : region;
  try {
    std::shared_ptr<const Model> model;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      model = model_;
    }
    if (!spec.empty()) resolve_region(model->like(), spec);  // throws for a region it lacks
  } catch (const Error& e) {
    report_error(fmt::format("/choreo/joints '{}': {}, ignored", printable(region), e.what()), true);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  controls_.joints = std::move(spec);
  controls_changed();
}

void LiveStream::set_temperature(float temperature) {
  if (std::optional<std::string> why = control_error(kTemperature, temperature)) {
    report_error(fmt::format("/choreo/temperature: {}; ignored", *why), true);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  controls_.temperature = temperature;
  controls_changed();
}

void LiveStream::set_seed(uint64_t seed) {
  std::lock_guard<std::mutex> lock(mutex_);
  controls_.seed = seed;
  controls_changed();
}

void LiveStream::set_paused(bool paused) {
  std::lock_guard<std::mutex> lock(mutex_);
  controls_.paused = paused;
  controls_changed();
}

void LiveStream::set_model(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  next_model_ = path;
  wake_producer_.notify_all();
}

void LiveStream::set_prompt(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  next_prompt_ = path;
  wake_producer_.notify_all();
}

void LiveStream::respond() {
  if (!options_.input) {
    report_error("/choreo/respond: no performer's stream to respond to (--input-osc), ignored", true);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  respond_pending_ = true;
  wake_producer_.notify_all();
}

bool LiveStream::answer(std::unique_lock<std::mutex>& lock, bool in_place) {
  lock.unlock();
  std::string error;
  bool answered = false;
  try {
    const Motion performer =
        options_.input->latest(source_->respond_frames(), model_fps_of(model_->like()));
    // The partner waits quietly for a dancer; an explicit respond says there is none yet.
    if (performer.frames > 0 || !in_place) {
      source_->respond(performer, in_place);
      answered = true;
    }
  } catch (const std::exception& e) {
    error = fmt::format("{}: {}", in_place ? "partner" : "/choreo/respond", e.what());
  }
  lock.lock();
  if (!error.empty()) {
    stats_.last_error = error;
    if (options_.log) options_.log(error);
    return false;
  }
  if (answered) ++stats_.responses;
  return answered;
}

LiveStats LiveStream::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LiveStats s = stats_;
  s.controls = controls_;
  return s;
}

Motion LiveStream::recent_frames(int count) const {
  // Newest first from the queue, then what was played, while the frames are of one model.
  std::vector<const Queued*> newest_first;
  for (auto it = queued_.rbegin(); it != queued_.rend() && int(newest_first.size()) < count; ++it)
    newest_first.push_back(&*it);
  for (auto it = played_.rbegin(); it != played_.rend() && int(newest_first.size()) < count; ++it)
    newest_first.push_back(&*it);
  if (newest_first.empty()) return Motion();
  const auto& chunk = newest_first.front()->chunk;
  size_t same = 0;
  while (same < newest_first.size() &&
         newest_first[same]->room.size() == size_t(chunk->shape.points) * 3)
    ++same;
  Motion recent = chunk->shape;
  recent.frames = int(same);
  recent.positions.clear();
  for (size_t k = same; k-- > 0;)
    recent.positions.insert(recent.positions.end(), newest_first[k]->room.begin(), newest_first[k]->room.end());
  return recent;
}

int LiveStream::drop_queued() {
  const int n = int(queued_.size());
  queued_.clear();
  return n;
}

bool LiveStream::switch_source(std::unique_lock<std::mutex>& lock) {
  const std::optional<std::string> model_path = std::exchange(next_model_, std::nullopt);
  const std::optional<std::string> prompt_path = std::exchange(next_prompt_, std::nullopt);
  lock.unlock();
  std::string what;
  try {
    std::shared_ptr<const Model> model = model_;
    if (model_path) {
      what = fmt::format("/choreo/model '{}'", printable(*model_path));
      model = std::make_shared<const Model>(Model::load(*model_path, "cpu"));
    }
    std::optional<Motion> prompt = prompt_;
    int start = prompt_start_;
    if (prompt_path) {
      what = fmt::format("/choreo/prompt '{}'", printable(*prompt_path));
      prompt = read_motion(*prompt_path);
      start = 0;
    }
    // A model of other points cannot continue the old prompt: it starts afresh instead.
    if (model_path && !prompt_path && prompt && prompt->points != model->points()) prompt.reset();
    auto source = make_live_source(model, prompt ? &*prompt : nullptr, start);
    lock.lock();
    source_ = std::move(source);
    context_frames_ = source_->context_frames();
    model_ = std::move(model);
    prompt_ = std::move(prompt);
    prompt_start_ = start;
    stats_.model = to_string(model_->family());
    // The new source's first chunk replaces what the old one had queued.
    return drop_queued() > 0;
  } catch (const std::exception& e) {
    if (!lock.owns_lock()) lock.lock();
    stats_.last_error = fmt::format("{}: {} (still playing the previous one)", what, e.what());
    if (options_.log) options_.log(stats_.last_error);
    return false;
  }
}

void LiveStream::hold_feet(Motion& chunk, bool cut) {
  if (foot_lock_names_ != chunk.names) {  // the first chunk, or a model of other points
    foot_lock_names_ = chunk.names;
    foot_lock_.reset();
    try {
      foot_lock_.emplace(chunk, FootLockOptions{}, "the model's frames");
    } catch (const std::exception& e) {
      if (options_.log) options_.log(fmt::format("--clean-feet: {} (its feet are sent as they are)", e.what()));
    }
  } else if (cut && foot_lock_) {
    foot_lock_->reset();  // the stream jumps: no foot is held across it
  }
  // What the sender sends is what the model continues from: a held foot stays held.
  if (foot_lock_) foot_lock_->apply(chunk);
}

// Makes one chunk and queues it; false when generation failed (reported; the caller waits a
// little before trying again, so a broken model does not spin). `cut`: see LiveSource.
bool LiveStream::produce_one(std::unique_lock<std::mutex>& lock, bool cut, int dropped) {
  const LiveControls controls = controls_;
  const int64_t version = controls_version_;
  const Motion recent = recent_frames(source_->context_frames());
  const int frames = kChunk;
  lock.unlock();
  std::vector<Queued> made;
  std::string error;
  try {
    Motion chunk = source_->next_chunk(recent, controls, frames, cut, dropped);
    if (options_.clean_feet) hold_feet(chunk, cut);
    // The rig's T-pose is read once, from the first frames made (a model of another body, put
    // in later, starts a new one).
    if (options_.rig && (!rig_reference_ || rig_reference_->names != chunk.names)) rig_reference_ = chunk;
    const Motion shown = options_.rig ? on_live_rig(*options_.rig, chunk, *rig_reference_) : chunk;
    auto shared = std::make_shared<Chunk>(Chunk{chunk.slice(0, 0), live_body(shown), version});
    for (int t = 0; t < chunk.frames; ++t) {
      const float* p = chunk.at(t, 0);
      made.push_back({shared, std::vector<float>(p, p + size_t(chunk.points) * 3),
                      make_live_frame(shown, t, options_.convention)});
    }
  } catch (const std::exception& e) {
    error = fmt::format("generating: {}", e.what());
  }
  lock.lock();
  if (!error.empty()) {
    stats_.last_error = error;
    if (options_.log) options_.log(error);
    return false;
  }
  for (auto& q : made) queued_.push_back(std::move(q));
  ++stats_.chunks;
  first_frame_.notify_all();
  return true;
}

void LiveStream::produce() {
  std::unique_lock<std::mutex> lock(mutex_);
  int64_t made_with = -1;  // the controls version the queued frames were made with
  bool cut = false;        // queued frames were dropped since the last chunk
  int dropped = 0;         // ... this many of the source's own (0 after a switch: unknown)
  const bool partner = options_.partner && options_.input;
  const auto phrase = [&] {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(
        source_->phrase_frames() / model_fps_of(model_->like())));
  };
  auto next_answer = std::chrono::steady_clock::now() + phrase();
  while (!stopping_) {
    const size_t low_water = size_t(queue_frames(model_fps_of(model_->like())));
    const auto ready = [&] {
      return stopping_ || next_model_ || next_prompt_ || respond_pending_ ||
             (!controls_.paused && (controls_version_ != made_with || queued_.size() < low_water));
    };
    if (partner) wake_producer_.wait_until(lock, next_answer, ready);
    else wake_producer_.wait(lock, ready);
    if (stopping_) break;
    if (partner && std::chrono::steady_clock::now() >= next_answer) {
      // The queued frames play out: the answer follows them, from where the stream stands.
      answer(lock, /*in_place=*/true);
      next_answer = std::chrono::steady_clock::now() + phrase();
      continue;
    }
    if (!ready()) continue;  // the partner's timer woke it, nothing else to do
    if (respond_pending_) {
      respond_pending_ = false;
      // The source continues the performer now (not the stream's frames: no cut).
      if (answer(lock, /*in_place=*/false)) drop_queued(), cut = false, dropped = 0;
      continue;
    }
    if (next_model_ || next_prompt_) {
      cut = switch_source(lock) || cut;
      dropped = 0;  // a new source: nothing of its own to take back
      continue;
    }
    // Frames made with older controls go, unless nothing was made yet: the stream holds its
    // pose for the few milliseconds a short chunk takes, rather than play them out.
    if (made_with != controls_version_ && made_with >= 0) {
      const int n = drop_queued();
      if (n > 0 && (!cut || dropped > 0)) dropped += n;
      cut = n > 0 || cut;
    }
    made_with = controls_version_;
    if (produce_one(lock, cut, dropped)) cut = false, dropped = 0;
    else wake_producer_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stopping_; });
  }
}

void LiveStream::send_loop() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    first_frame_.wait(lock, [&] { return stopping_ || !queued_.empty(); });
    if (stopping_) return;
  }
  FrameClock clock(options_.fps);
  double phase = 0;  // how far (in model frames) the stream is past the frame playing
  int64_t last_frame = 0;
  std::deque<FrameClock::Clock::time_point> recent_sends;
  std::string last_logged_error;
  int64_t latency_measured_for = 0;  // the controls version whose first frame was timed
  int64_t shown_measured_for = 0;    // ... whose first frame, interpolated towards, was timed
  while (true) {
    const int64_t k = clock.wait_next();
    LiveFrame frame;
    std::shared_ptr<const Chunk> chunk;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) break;
      // The frame playing is played_.back(): the next chunk continues from it.
      auto next = [&] {
        played_.push_back(std::move(queued_.front()));
        queued_.pop_front();
      };
      if (played_.empty()) {
        next();
      } else if (!controls_.paused) {
        phase += double(k - last_frame) * model_fps_of(played_.back().chunk->shape) / options_.fps;
        for (; phase >= 1 && !queued_.empty(); phase -= 1) next();
        if (phase >= 1) {
          ++stats_.starved;
          phase = 1;  // hold the pose until generation catches up, then go on from there
        }
        while (played_.size() > size_t(std::max(1, context_frames_))) played_.pop_front();
      }
      const Queued& current = played_.back();
      // Between two generated frames of one model: interpolate.
      if (!queued_.empty() && phase > 0 && phase < 1 &&
          queued_.front().chunk->body.names == current.chunk->body.names)
        frame = blend_live_frames(current.frame, queued_.front().frame, float(phase));
      else
        frame = current.frame;
      chunk = current.chunk;
      const auto since_change = [&] {
        return std::chrono::duration<double, std::milli>(FrameClock::Clock::now() - controls_changed_at_)
            .count();
      };
      const bool towards_new = !queued_.empty() && phase > 0 &&
                               queued_.front().chunk->controls_version == controls_version_;
      if (controls_version_ > shown_measured_for && (chunk->controls_version == controls_version_ || towards_new)) {
        shown_measured_for = controls_version_;
        stats_.control_shown_ms = since_change();
      }
      if (chunk->controls_version > latency_measured_for && chunk->controls_version == controls_version_) {
        latency_measured_for = chunk->controls_version;
        stats_.control_latency_ms = since_change();
      }
      if (queued_.size() < size_t(queue_frames(model_fps_of(chunk->shape)))) wake_producer_.notify_all();
      stats_.dropped = clock.dropped();
    }
    last_frame = k;
    const auto bytes = encode_bundle(
        layout_messages(options_.layout, chunk->body, frame, clock.seconds(k), options_.actor));
    std::string error;
    const bool sent = sender_.send(bytes, error);
    const auto now = FrameClock::Clock::now();
    recent_sends.push_back(now);
    while (recent_sends.size() > 2 && now - recent_sends.front() > std::chrono::seconds(1))
      recent_sends.pop_front();
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.frames_sent;
    if (recent_sends.size() > 1)
      stats_.fps = double(recent_sends.size() - 1) /
                   std::chrono::duration<double>(recent_sends.back() - recent_sends.front()).count();
    if (!sent) {
      ++stats_.send_errors;
      stats_.last_error = error;
      // Once per kind of error: a receiver that is down would otherwise fill the log.
      if (error != last_logged_error && options_.log) options_.log(error);
      last_logged_error = error;
    }
  }
}

}  // namespace choreo
