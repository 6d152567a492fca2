// Holds planted feet in a stream, frame by frame, from the frames before alone.
#include "edit/foot_lock.h"

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

using ik::V3;

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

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
  positive(options.release_speed, "release_speed");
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
    leg.bent.clear();
    for (Point& p : leg.points) {
      const int index = p.index, kind = p.kind;
      p = Point{};
      p.index = index, p.kind = kind;
    }
  }
}

double FootLock::weight(const Point& p) const {
  if (p.locked) return 1.0;
  if (p.ramp > 0 && p.since_release < p.ramp) return 1.0 - smoothstep(double(p.since_release) / p.ramp);
  return 0.0;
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

  // The grounds and the glide, from the stream so far (this frame included).
  for (const Leg& leg : legs_)
    for (const Point& p : leg.points) push_bounded(heights_[p.kind], raw.at(f, p.index)[up_], history * legs_.size());
  for (int k = 0; k < 2; ++k)
    if (!heights_[k].empty()) ground_[k] = quantile_of(heights_[k], 0.05);
  const double height_limit = o.height_fraction * leg_length_;
  for (const Leg& leg : legs_)
    for (const Point& p : leg.points)
      if (p.has_last && raw.at(f, p.index)[up_] - ground_[p.kind] <= height_limit)
        push_bounded(low_speeds_, ik::norm(ik::get(raw, f, p.index) - p.last_raw) * fps,
                     history * legs_.size() * 2);
  speed_limit_ = std::max(o.speed_fraction * leg_length_, o.glide_factor * quantile_of(low_speeds_, 0.5));

  for (Leg& leg : legs_) {
    for (Point& p : leg.points) {
      const V3 at = ik::get(raw, f, p.index);
      const double hold = p.locked ? o.release_factor : 1.0;
      const double speed = p.has_last ? ik::norm(at - p.last_raw) * fps : 0.0;
      const bool planted = raw.at(f, p.index)[up_] - ground_[p.kind] <= hold * height_limit &&
                           speed <= hold * speed_limit_;
      if (!p.locked && planted) {
        p.locked = true;
        p.lock = at + p.offset;  // where it is shown: planting does not move it
        ++contacts_;
      } else if (p.locked && !planted) {
        p.locked = false;
        p.released_offset = p.offset;
        p.since_release = 0;
        const double seconds = ik::norm(p.offset) / (options_.release_speed * leg_length_);
        p.ramp = int(std::ceil(std::clamp(seconds, options_.min_blend_seconds, options_.max_blend_seconds) * fps));
      }
      if (p.locked) {
        V3 d = p.lock - at;
        const double cap = options_.hold_fraction * leg_length_, n = ik::norm(d);
        if (n > cap) p.lock = at + (cap / n) * (p.lock - at), d = p.lock - at;
        p.offset = d;
      } else if (p.since_release < p.ramp) {
        ++p.since_release;
        p.offset = (1.0 - smoothstep(double(p.since_release) / p.ramp)) * p.released_offset;
      } else {
        p.offset = {};
      }
      p.last_raw = at;
      p.has_last = true;
    }

    // The least bend of the last 0.2 s, as bent_of takes it (a frame's own wanders).
    push_bounded(leg.bent, ik::leg_bent(raw, f, leg.ik.chain), size_t(std::max(1.0, 0.2 * fps)));
    const double bent = *std::min_element(leg.bent.begin(), leg.bent.end());
    const Point& a = leg.points[0];
    const bool has_toe = leg.points.size() > 1;
    const double wa = weight(a), wt = has_toe ? weight(leg.points[1]) : 0.0;
    const V3 off_a = a.offset, off_t = has_toe ? leg.points[1].offset : V3{};
    if (ik::norm(off_a) == 0 && ik::norm(off_t) == 0) continue;  // nothing held: the frame stays
    // Each point toward its own hold, and as far as it is not held, along with the other's.
    const V3 ankle_to = ik::get(raw, f, a.index) + off_a + (1 - wa) * off_t;
    const V3 toe_to = has_toe ? ik::get(raw, f, leg.points[1].index) + off_t + (1 - wt) * off_a : ankle_to;
    ik::place_foot(frames, raw, f, leg.ik, ankle_to, toe_to, bent, /*turn_foot=*/false, leg.bend, out_of_reach_);
  }
}

}  // namespace choreo
