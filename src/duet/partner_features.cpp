#include "duet/partner_features.h"

#include <algorithm>
#include <cmath>

#include "duet/duet_measures.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

DancerFrames dancer_frames(const Motion& take, const std::string& what) {
  return dancer_frames(take, require_facing_groups(take, what));
}

DancerFrames dancer_frames(const Motion& take, const FacingGroups& groups) {
  const DancerPlace track = dancer_place(take, groups);
  DancerFrames d;
  d.frames = take.frames;
  d.points = take.points;
  d.fps = take.fps;
  d.up = take.up;
  d.ca = track.ca;
  d.cb = track.cb;
  d.yaw = track.yaw;
  d.pose = take.positions;
  const auto [a, b] = rotation_plane(take.up);
  for (int f = 0; f < take.frames; ++f) {
    const double c = std::cos(-d.yaw[f]), s = std::sin(-d.yaw[f]);
    for (int p = 0; p < take.points; ++p) {
      float* q = &d.pose[(size_t(f) * take.points + p) * 3];
      q[a] -= d.ca[f];
      q[b] -= d.cb[f];
      rotate_point_about_up(q, take.up, c, s);
    }
  }
  return d;
}

namespace {

// A dancer's travel forward and to the left in his own frame, and his turn, at frame f (units/s,
// rad/s), from the frame before (the first frame stands still), so that live input, which sees
// only what has arrived, reads as a whole take does.
void own_rates(const DancerFrames& d, int f, float* out) {
  const int from = f > 0 ? f - 1 : 0;
  const double phi = d.yaw[f] + forward_angle(d.up);
  const double da = (d.ca[f] - d.ca[from]) * d.fps, db = (d.cb[f] - d.cb[from]) * d.fps;
  out[0] = float(da * std::cos(phi) + db * std::sin(phi));
  out[1] = float(-da * std::sin(phi) + db * std::cos(phi));
  out[2] = (d.yaw[f] - d.yaw[from]) * d.fps;
}

double wrap(double a) { return a - 2 * M_PI * std::round(a / (2 * M_PI)); }

// The horizontal centre of `points` of a canonical pose placed at (ca, cb) facing `yaw`.
std::pair<double, double> placed_centre(const float* pose, const std::vector<int>& points, UpAxis up, double ca,
                                        double cb, double yaw) {
  const auto [a, b] = rotation_plane(up);
  double sa = 0, sb = 0;
  for (int p : points) sa += pose[p * 3 + a], sb += pose[p * 3 + b];
  sa /= double(points.size()), sb /= double(points.size());
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {ca + c * sa - s * sb, cb + s * sa + c * sb};
}

}  // namespace

int condition_dims(int points) { return points * 3 + 4; }
int partner_dims(int points) { return points * 3 + 7; }

std::vector<float> condition_features(const DancerFrames& g, float role) {
  const int dims = condition_dims(g.points), pose = g.points * 3;
  std::vector<float> out(size_t(g.frames) * dims);
  for (int f = 0; f < g.frames; ++f) {
    float* row = &out[size_t(f) * dims];
    std::copy_n(&g.pose[size_t(f) * pose], pose, row);
    own_rates(g, f, row + pose);
    row[pose + 3] = role;
  }
  return out;
}

std::vector<float> partner_targets(const DancerFrames& g, const DancerFrames& p) {
  const int dims = partner_dims(p.points), pose = p.points * 3;
  const double forward = forward_angle(g.up);
  std::vector<float> out(size_t(g.frames) * dims);
  for (int f = 0; f < g.frames; ++f) {
    float* row = &out[size_t(f) * dims];
    std::copy_n(&p.pose[size_t(f) * pose], pose, row);
    const double phi = g.yaw[f] + forward;
    const double da = p.ca[f] - g.ca[f], db = p.cb[f] - g.cb[f];
    row[pose] = float(da * std::cos(phi) + db * std::sin(phi));
    row[pose + 1] = float(-da * std::sin(phi) + db * std::cos(phi));
    row[pose + 2] = float(std::cos(p.yaw[f] - g.yaw[f]));
    row[pose + 3] = float(std::sin(p.yaw[f] - g.yaw[f]));
    own_rates(p, f, row + pose + 4);
  }
  return out;
}

PartnerPlacer::PartnerPlacer(const Motion& like, const BodyModel& body, PlacementOptions options)
    : like_(like.slice(0, 0)), body_(body), options_(std::move(options)), frame_(size_t(like.points) * 3) {}

void PartnerPlacer::place(const DancerFrames& g, int f, const float* row, float* out) {
  const int pose = like_.points * 3;
  const auto [a, b] = rotation_plane(like_.up);
  const double forward = forward_angle(g.up);
  // Where the model says she stands, in his frame.
  const double phi = g.yaw[f] + forward;
  const double anchor_a = g.ca[f] + row[pose] * std::cos(phi) - row[pose + 1] * std::sin(phi);
  const double anchor_b = g.cb[f] + row[pose] * std::sin(phi) + row[pose + 1] * std::cos(phi);
  const double anchor_yaw = g.yaw[f] + std::atan2(row[pose + 3], row[pose + 2]);
  if (!started_) {
    ca_ = anchor_a, cb_ = anchor_b, yaw_ = anchor_yaw;
    started_ = true;
  } else {
    // Her own step and turn, then drawn towards the anchor.
    // (Her step is in her frame after the turn, as own_rates measures it.)
    const double dt = 1.0 / g.fps;
    yaw_ += row[pose + 6] * dt;
    const double her = yaw_ + forward, step_f = row[pose + 4] * dt, step_s = row[pose + 5] * dt;
    ca_ += step_f * std::cos(her) - step_s * std::sin(her);
    cb_ += step_f * std::sin(her) + step_s * std::cos(her);
    const double k = options_.settle_seconds > 0 ? 1 - std::exp(-dt / options_.settle_seconds) : 1.0;
    ca_ += k * (anchor_a - ca_);
    cb_ += k * (anchor_b - cb_);
    yaw_ += k * wrap(anchor_yaw - yaw_);
  }
  std::copy_n(row, pose, frame_.data());
  if (!body_.empty()) project_onto_body(body_, frame_.data(), /*limit_joints=*/body_.has_joints());
  if (options_.min_torso > 0 && !options_.given_torso.empty() && !options_.partner_torso.empty()) {
    const auto [ga, gb] = placed_centre(&g.pose[size_t(f) * g.points * 3], options_.given_torso, g.up, g.ca[f],
                                        g.cb[f], g.yaw[f]);
    const auto [pa, pb] = placed_centre(frame_.data(), options_.partner_torso, like_.up, ca_, cb_, yaw_);
    const double da = pa - ga, db = pb - gb, d = std::hypot(da, db);
    if (d < options_.min_torso) {
      // Straight away from him; where the torsos coincide, away along his facing.
      const double ua = d > 1e-9 ? da / d : std::cos(phi), ub = d > 1e-9 ? db / d : std::sin(phi);
      ca_ += (options_.min_torso - d) * ua;
      cb_ += (options_.min_torso - d) * ub;
    }
  }
  const double c = std::cos(yaw_), s = std::sin(yaw_);
  for (int p = 0; p < like_.points; ++p) {
    float* q = out + size_t(p) * 3;
    std::copy_n(&frame_[size_t(p) * 3], 3, q);
    rotate_point_about_up(q, like_.up, c, s);
    q[a] += float(ca_);
    q[b] += float(cb_);
  }
}

Motion place_partner(const DancerFrames& g, const float* outputs, const Motion& like, const BodyModel& body,
                     const PlacementOptions& options) {
  Motion m(g.frames, like.points, g.fps);
  m.names = like.names;
  m.skeleton = like.skeleton;
  m.edges = like.edges;
  m.up = like.up;
  m.unit = like.unit;
  PartnerPlacer placer(like, body, options);
  const int dims = partner_dims(like.points);
  for (int f = 0; f < g.frames; ++f) placer.place(g, f, outputs + size_t(f) * dims, m.at(f, 0));
  return m;
}

Motion mirror_take(const Motion& take) {
  std::vector<int> partner = mirror_partners(take);
  if (partner.empty())
    for (int p = 0; p < take.points; ++p) partner.push_back(p);
  Motion m = take;
  for (int f = 0; f < take.frames; ++f)
    for (int p = 0; p < take.points; ++p) {
      std::copy_n(take.at(f, partner[p]), 3, m.at(f, p));
      m.at(f, p)[0] = -m.at(f, p)[0];
      if (take.has_mask()) m.set_valid(f, p, take.is_valid(f, partner[p]));
    }
  return m;
}

}  // namespace choreo
