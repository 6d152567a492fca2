// Holds planted feet in a stream, frame by frame, from the frames before alone.
#include "edit/foot_lock.h"

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

using ik::V3;

void push_bounded(std::deque<double>& d, double v, size_t limit) {
  d.push_back(v);
  while (d.size() > limit) d.pop_front();
}

double quantile_of(const std::deque<double>& d, double q) {
  return quantile(std::vector<double>(d.begin(), d.end()), q);
}

}  // namespace

FootLock::FootLock(const Motion& like, const FootLockOptions& options, const std::string& what)
    : options_(options), up_(up_index(like.up)) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw_bad_argument(std::string("foot lock: ") + name + " must be a positive number");
  };
  positive(options.contacts.height_fraction, "height_fraction");
  positive(options.contacts.speed_fraction, "speed_fraction");
  positive(options.history_seconds, "history_seconds");
  positive(options.hold_fraction, "hold_fraction");
  positive(options.blend_acceleration, "blend_acceleration");
  if (!(options.contacts.release_factor >= 1) || !(options.min_blend_seconds >= 0) ||
      !(options.max_blend_seconds >= options.min_blend_seconds) || !std::isfinite(options.max_blend_seconds))
    throw_bad_argument("foot lock: need release_factor >= 1 and 0 <= min_blend_seconds <= max_blend_seconds");
  for (const LegChain& c : legs_of(like, what)) {
    Leg leg;
    leg.ik = ik::leg_ik(like, c);
    leg.points.push_back({});
    leg.points.back().index = c.ankle;
    if (c.toe >= 0) {
      leg.points.push_back({});
      leg.points.back().index = c.toe;
      leg.points.back().kind = 1;
    }
    legs_.push_back(std::move(leg));
  }
}

void FootLock::reset() {
  for (Leg& leg : legs_) {
    Leg fresh;
    fresh.ik = leg.ik;
    for (const Point& p : leg.points) fresh.points.push_back(Point{p.index, p.kind});
    leg = std::move(fresh);
  }
}

// A stream cannot see a leg about to swing through straight (clean_feet's bent_of looks 0.2 s
// ahead), where the IK's knee would jump: the knee's correction changes by at most
// max_knee_step of a leg per 1/30 s, and the foot goes where that knee lets it (the shin toward
// the target), bones kept.
void FootLock::limit_knee(Motion& frames, const Motion& raw, int f, Leg& leg, V3 target, double fps) {
  const LegChain& c = leg.ik.chain;
  const V3 hip = ik::get(raw, f, c.hip), raw_knee = ik::get(raw, f, c.knee), raw_ankle = ik::get(raw, f, c.ankle);
  const V3 knee = ik::get(frames, f, c.knee), ankle = ik::get(frames, f, c.ankle);
  V3 correction = knee - raw_knee;
  const V3 change = correction - leg.knee_correction;
  const double step = options_.max_knee_step * leg_length_ * 30.0 / fps;
  if (ik::norm(change) > step) {
    correction = leg.knee_correction + (step / ik::norm(change)) * change;
    const double thigh = ik::norm(raw_knee - hip), shin = ik::norm(raw_ankle - raw_knee);
    V3 to_knee = raw_knee + correction - hip;
    if (ik::norm(to_knee) > 0 && thigh > 0 && shin > 0) {
      const V3 new_knee = hip + (thigh / ik::norm(to_knee)) * to_knee;
      V3 to_ankle = target - new_knee;
      if (ik::norm(to_ankle) <= 0) to_ankle = raw_ankle - raw_knee;
      const V3 new_ankle = new_knee + (shin / ik::norm(to_ankle)) * to_ankle;
      const V3 knee_move = new_knee - knee, ankle_move = new_ankle - ankle;
      for (int p = 0; p < frames.points; ++p) {
        const V3 d = leg.ik.foot[size_t(p)] ? ankle_move : leg.ik.with_knee[size_t(p)] ? knee_move : V3{};
        if (ik::norm(d) == 0) continue;
        float* x = frames.at(f, p);
        x[0] = float(x[0] + d.x), x[1] = float(x[1] + d.y), x[2] = float(x[2] + d.z);
      }
      correction = new_knee - raw_knee;
    }
  }
  leg.knee_correction = correction;
}

void FootLock::apply(Motion& frames) {
  if (!legs_.empty() && frames.points <= legs_.front().ik.chain.hip)
    throw_bad_argument("foot lock: the frames have other points than the stream it was made for");
  const Motion raw = frames;
  for (int f = 0; f < frames.frames; ++f) clean_frame(frames, raw, f);
}

void FootLock::clean_frame(Motion& frames, const Motion& raw, int f) {
  const double fps = raw.fps > 0 ? raw.fps : 30.0;
  for (const Leg& leg : legs_) {
    const LegChain& c = leg.ik.chain;
    for (int p : {c.hip, c.knee, c.ankle, c.toe})
      if (p >= 0 && !raw.is_valid(f, p)) return;  // a gap in the stream: left as it is
  }
  if (leg_length_ <= 0) {
    for (const Leg& leg : legs_) {
      const LegChain& c = leg.ik.chain;
      leg_length_ += (ik::norm(ik::get(raw, f, c.knee) - ik::get(raw, f, c.hip)) +
                      ik::norm(ik::get(raw, f, c.ankle) - ik::get(raw, f, c.knee))) / double(legs_.size());
    }
    if (leg_length_ <= 0) return;
  }
  const size_t history = size_t(std::max(1.0, options_.history_seconds * fps));
  const FootContactOptions& o = options_.contacts;

  // The grounds, the glide and the feet's acceleration scale, from the stream so far.
  for (const Leg& leg : legs_)
    for (const Point& p : leg.points) push_bounded(heights_[p.kind], raw.at(f, p.index)[up_], history * legs_.size());
  for (int k = 0; k < 2; ++k)
    if (!heights_[k].empty()) ground_[k] = quantile_of(heights_[k], 0.05);
  const double height_limit = o.height_fraction * leg_length_;
  for (const Leg& leg : legs_)
    for (const Point& p : leg.points) {
      if (leg.frames_seen < 1) continue;
      const V3 at = ik::get(raw, f, p.index);
      if (raw.at(f, p.index)[up_] - ground_[p.kind] <= height_limit)
        push_bounded(low_speeds_, ik::norm(at - p.last_raw) * fps, history * legs_.size() * 2);
      if (leg.frames_seen >= 2)
        push_bounded(accelerations_, ik::norm(at - 2.0 * p.last_raw + p.before_last_raw) * fps * fps,
                     history * legs_.size() * 2);
    }
  speed_limit_ = std::max(o.speed_fraction * leg_length_, o.glide_factor * quantile_of(low_speeds_, 0.5));
  const double acceleration_limit = options_.blend_acceleration * quantile_of(accelerations_, 0.95);
  const double settle = std::exp(-1.0 / (std::max(1e-6, options_.settle_seconds) * fps));

  for (Leg& leg : legs_) {
    // The foot is down while its ankle or its toe is (each by its own ground), with the
    // hysteresis of foot_contacts once it is held.
    const double hold = leg.locked ? o.release_factor : 1.0;
    bool planted = false;
    for (const Point& p : leg.points) {
      const double speed = leg.frames_seen >= 1 ? ik::norm(ik::get(raw, f, p.index) - p.last_raw) * fps : 0.0;
      planted = planted || (raw.at(f, p.index)[up_] - ground_[p.kind] <= hold * height_limit &&
                            speed <= hold * speed_limit_);
    }
    const int ankle = leg.ik.chain.ankle;
    const V3 at = ik::get(raw, f, ankle);
    const V3 raw_velocity = leg.frames_seen >= 1 ? fps * (at - leg.points[0].last_raw) : V3{};
    // A hold the model's foot has left farther than hold_fraction of a leg is let go as if the
    // foot had lifted: dragging it along kept the leg stretched and snapped the knee.
    const bool strayed = leg.locked && ik::norm(leg.lock + (1.0 / fps) * leg.glide - at) >
                                           options_.hold_fraction * leg_length_;
    // The first half second only reads the stream: its ground is not known yet.
    if (!leg.locked && planted && leg.frames_seen >= 0.5 * fps) {
      // Held where it is shown, still moving as it was shown moving: the hold settles from that
      // speed over settle_seconds instead of stopping the foot in one frame.
      leg.locked = true;
      leg.lock = at + leg.shown;
      // Along the floor only (a foot coming down would sink through it), and no faster than
      // a quarter of the planted speed: a foot still catching up with a ramp would skate on.
      V3 along = leg.shown_velocity;
      (up_ == 1 ? along.y : along.z) = 0;
      const double most = 0.25 * speed_limit_;
      leg.glide = ik::norm(along) > most ? (most / ik::norm(along)) * along : along;
      ++contacts_;
    } else if (leg.locked && (!planted || strayed)) {
      // Let go along a cubic Hermite from the hold's offset and speed to none, long enough that
      // its peak acceleration (6 offset / T² + 4 speed / T) stays within the limit.
      leg.locked = false;
      leg.released_offset = leg.offset;
      leg.released_slope = leg.glide - raw_velocity;
      leg.since_release = 0;
      const double d = ik::norm(leg.offset), v = ik::norm(leg.released_slope), a = acceleration_limit;
      const double seconds = a > 0 ? (4 * v + std::sqrt(16 * v * v + 24 * a * d)) / (2 * a) : options_.min_blend_seconds;
      leg.ramp = int(std::ceil(std::clamp(seconds, options_.min_blend_seconds, options_.max_blend_seconds) * fps));
    }
    if (leg.locked) {
      leg.lock = leg.lock + (1.0 / fps) * leg.glide;
      leg.glide = settle * leg.glide;
      leg.offset = leg.lock - at;
    } else if (leg.since_release < leg.ramp) {
      ++leg.since_release;
      const double u = double(leg.since_release) / leg.ramp, T = leg.ramp / fps;
      leg.offset = (2 * u * u * u - 3 * u * u + 1) * leg.released_offset +
                   ((u * u * u - 2 * u * u + u) * T) * leg.released_slope;
    } else {
      leg.offset = {};
    }
    for (Point& p : leg.points) {
      p.before_last_raw = p.last_raw;
      p.last_raw = ik::get(raw, f, p.index);
    }

    // The least bend of the last 0.2 s, as bent_of takes it (a frame's own wanders).
    push_bounded(leg.bent, ik::leg_bent(raw, f, leg.ik.chain), size_t(std::max(1.0, 0.2 * fps)));
    const double bent = *std::min_element(leg.bent.begin(), leg.bent.end());
    if (ik::norm(leg.offset) > 0) {
      const V3 ankle_to = at + leg.offset;
      ik::place_foot(frames, raw, f, leg.ik, ankle_to, ankle_to, bent, /*turn_foot=*/false, leg.bend, out_of_reach_);
    }
    limit_knee(frames, raw, f, leg, at + leg.offset, fps);
    // Where the ankle is shown (the IK may fall short of the hold): a hold that begins next
    // frame starts from there.
    const V3 shown_at = ik::get(frames, f, ankle);
    leg.shown_velocity = leg.frames_seen >= 1 ? fps * (shown_at - leg.last_shown_at) : V3{};
    leg.last_shown_at = shown_at;
    leg.shown = shown_at - at;
    ++leg.frames_seen;
  }
}

}  // namespace choreo
