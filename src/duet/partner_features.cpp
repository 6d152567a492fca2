#include "duet/partner_features.h"

#include <algorithm>
#include <cmath>

#include "duet/duet_measures.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

DancerFrames dancer_frames(const Motion& take, const std::string& what) {
  const DancerTrack track = dancer_track(take, what);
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

int condition_dims(int points) { return points * 3 + 4; }
int partner_dims(int points) { return points * 3 + 4; }

std::vector<float> condition_features(const DancerFrames& g, float role) {
  const int dims = condition_dims(g.points), pose = g.points * 3;
  const double forward = forward_angle(g.up);
  std::vector<float> out(size_t(g.frames) * dims);
  for (int f = 0; f < g.frames; ++f) {
    float* row = &out[size_t(f) * dims];
    std::copy_n(&g.pose[size_t(f) * pose], pose, row);
    // Rates from the frame before (the first frame stands still), so that live input, which
    // sees only what has arrived, reads as a whole take does.
    const int from = f > 0 ? f - 1 : 0, to = f;
    const double phi = g.yaw[f] + forward;
    const double da = (g.ca[to] - g.ca[from]) * g.fps, db = (g.cb[to] - g.cb[from]) * g.fps;
    row[pose] = float(da * std::cos(phi) + db * std::sin(phi));
    row[pose + 1] = float(-da * std::sin(phi) + db * std::cos(phi));
    row[pose + 2] = (g.yaw[to] - g.yaw[from]) * g.fps;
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
  }
  return out;
}

Motion place_partner(const DancerFrames& g, const float* outputs, const Motion& like,
                     const BodyModel& body) {
  Motion m(g.frames, like.points, g.fps);
  m.names = like.names;
  m.skeleton = like.skeleton;
  m.edges = like.edges;
  m.up = like.up;
  m.unit = like.unit;
  const int dims = partner_dims(like.points), pose = like.points * 3;
  const auto [a, b] = rotation_plane(like.up);
  const double forward = forward_angle(g.up);
  double previous = 0.0;
  std::vector<float> frame(pose);
  for (int f = 0; f < g.frames; ++f) {
    const float* row = outputs + size_t(f) * dims;
    double relative = std::atan2(row[pose + 3], row[pose + 2]);
    if (f > 0) relative -= 2 * M_PI * std::round((relative - previous) / (2 * M_PI));
    previous = relative;
    const double phi = g.yaw[f] + forward, yaw = g.yaw[f] + relative;
    const double ca = g.ca[f] + row[pose] * std::cos(phi) - row[pose + 1] * std::sin(phi);
    const double cb = g.cb[f] + row[pose] * std::sin(phi) + row[pose + 1] * std::cos(phi);
    std::copy_n(row, pose, frame.data());
    if (!body.empty()) project_onto_body(body, frame.data(), /*limit_joints=*/body.has_joints());
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (int p = 0; p < like.points; ++p) {
      float* q = m.at(f, p);
      std::copy_n(&frame[size_t(p) * 3], 3, q);
      rotate_point_about_up(q, like.up, c, s);
      q[a] += float(ca);
      q[b] += float(cb);
    }
  }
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
