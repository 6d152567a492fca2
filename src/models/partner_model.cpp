#include "models/partner_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "duet/duet_measures.h"
#include "duet/partner_features.h"
#include "motion/body_regions.h"
#include "models/model_file.h"
#include "models/network.h"
#include "models/partner_net.h"
#include "motion/error.h"
#include "preprocess/coordinates.h"
#include "preprocess/resample.h"

namespace choreo {
namespace {

std::vector<float> floats(const nlohmann::json& j, const char* key, size_t size, const std::string& path) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != size)
    throw_bad_input(path, fmt::format("duet metadata: '{}' must be an array of {} numbers", key, size));
  return j[key].get<std::vector<float>>();
}

}  // namespace

bool is_partner_model_file(const std::string& path) {
  try {
    const ModelInfo info = read_model_info(path);
    return info.meta.is_object() && info.meta.contains("kind") && info.meta["kind"] == kPartnerModelKind;
  } catch (const std::exception&) {
    return false;
  }
}

nlohmann::json to_json(const PartnerMeta& m) {
  nlohmann::json bodies;
  for (DuetRole role : {DuetRole::Lead, DuetRole::Follow}) {
    const BodyModel& b = m.body(role);
    bodies[to_string(role)] = {{"bones", b.to_json()}, {"joints", b.joints_to_json()}};
  }
  return {{"fps", m.fps},
          {"height", m.height},
          {"settle_seconds", m.settle_seconds},
          {"hidden", m.hidden},
          {"layers", m.layers},
          {"shapes", {{"lead", motion_shape_to_json(m.lead_shape)}, {"follow", motion_shape_to_json(m.follow_shape)}}},
          {"bodies", bodies},
          {"input_mean", m.input_mean},
          {"input_std", m.input_std},
          {"output_mean", m.output_mean},
          {"output_std", m.output_std},
          {"training", m.training}};
}

PartnerMeta partner_meta_from_json(const nlohmann::json& j, const std::string& path) {
  PartnerMeta m;
  try {
    if (!j.is_object() || !j.contains("shapes") || !j.contains("bodies"))
      throw_bad_input(path, "duet metadata lacks 'shapes' or 'bodies'");
    m.fps = j.at("fps").get<float>();
    m.hidden = j.at("hidden").get<int>();
    m.layers = j.at("layers").get<int>();
    if (!(m.fps > 0) || m.hidden < 1 || m.layers < 1)
      throw_bad_input(path, "duet metadata: fps, hidden and layers must be positive");
    m.lead_shape = motion_shape_from_json(j["shapes"].at("lead"), path);
    m.follow_shape = motion_shape_from_json(j["shapes"].at("follow"), path);
    if (m.lead_shape.points != m.follow_shape.points || m.lead_shape.points < 1)
      throw_bad_input(path, "duet metadata: the lead's and the follower's shapes differ in points");
    for (DuetRole role : {DuetRole::Lead, DuetRole::Follow}) {
      const nlohmann::json& b = j["bodies"].at(to_string(role));
      BodyModel body = BodyModel::from_json(b.at("bones"), m.points());
      body.read_joints(b.at("joints"));
      (role == DuetRole::Lead ? m.lead_body : m.follow_body) = body;
    }
    const size_t in = condition_dims(m.points()), out = partner_dims(m.points());
    m.input_mean = floats(j, "input_mean", in, path);
    m.input_std = floats(j, "input_std", in, path);
    m.output_mean = floats(j, "output_mean", out, path);
    m.output_std = floats(j, "output_std", out, path);
    for (const auto* v : {&m.input_mean, &m.input_std, &m.output_mean, &m.output_std})
      for (float x : *v)
        if (!std::isfinite(x)) throw_bad_input(path, "duet metadata: a feature's mean or spread is not finite");
    for (const auto* v : {&m.input_std, &m.output_std})
      for (float x : *v)
        if (!(x > 0)) throw_bad_input(path, "duet metadata: a feature's spread is not positive");
    if (j.contains("training")) m.training = j["training"];
    m.height = j.value("height", 0.0f);
    m.settle_seconds = j.value("settle_seconds", 0.1f);
    if (!(m.height >= 0) || !(m.settle_seconds >= 0))
      throw_bad_input(path, "duet metadata: height and settle_seconds must be >= 0");
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(path, fmt::format("bad duet metadata: {}", e.what()));
  }
  return m;
}

PlacementOptions PartnerMeta::placement(DuetRole given_role) const {
  PlacementOptions o;
  o.settle_seconds = settle_seconds;
  o.min_torso = float(1.25 * kClashFraction * height);
  const auto torso = [](const Motion& shape) {
    for (const std::string& region : regions_of(shape))
      if (region == "torso") return resolve_region(shape, "torso");
    return std::vector<int>{};
  };
  o.given_torso = torso(shape(given_role));
  o.partner_torso = torso(shape(other_role(given_role)));
  return o;
}

struct PartnerModel::Impl {
  PartnerMeta meta;
  mutable PartnerNet net{nullptr};
  std::string path;

  // Normalised inputs (rows, in) -> outputs (rows, out) in features, carrying `state`.
  std::vector<float> run(const std::vector<float>& inputs, int rows, PartnerNetImpl::State* state) const {
    const int in = int(meta.input_mean.size()), out = int(meta.output_mean.size());
    std::vector<float> x(inputs);
    for (int r = 0; r < rows; ++r)
      for (int k = 0; k < in; ++k) {
        float& v = x[size_t(r) * in + k];
        v = (v - meta.input_mean[k]) / meta.input_std[k];
      }
    torch::NoGradGuard no_grad;
    torch::Tensor y = net->forward(torch::from_blob(x.data(), {1, rows, in}).clone(), state).contiguous();
    std::vector<float> result(y.data_ptr<float>(), y.data_ptr<float>() + size_t(rows) * out);
    for (int r = 0; r < rows; ++r)
      for (int k = 0; k < out; ++k) {
        float& v = result[size_t(r) * out + k];
        v = v * meta.output_std[k] + meta.output_mean[k];
      }
    return result;
  }

  void check_given(const Motion& given, DuetRole role, const std::string& what) const {
    const Motion& shape = meta.shape(role);
    require_same_points(given, meta.points(), shape.names, what, fmt::format("the model's {}", to_string(role)));
  }
};

PartnerModel::PartnerModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PartnerModel::PartnerModel(PartnerModel&&) noexcept = default;
PartnerModel& PartnerModel::operator=(PartnerModel&&) noexcept = default;
PartnerModel::~PartnerModel() = default;

PartnerModel PartnerModel::load(const std::string& path) {
  ModelFile file = read_model_file(path);
  if (!file.meta.is_object() || !file.meta.contains("kind") || file.meta["kind"] != kPartnerModelKind)
    throw_bad_input(path, "not a duet partner model (choreo train duet makes one); for rnn, pose-ae "
                          "and seq-vae models use generate, vary and sample");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (!file.meta.contains("duet")) throw_bad_input(path, "duet metadata missing ('duet')");
  impl->meta = partner_meta_from_json(file.meta["duet"], path);
  const PartnerMeta& m = impl->meta;
  impl->net = PartnerNet(condition_dims(m.points()), partner_dims(m.points()), m.hidden, m.layers);
  load_weights(*impl->net, file.weights, torch::kCPU, path);
  impl->net->eval();
  return PartnerModel(std::move(impl));
}

const PartnerMeta& PartnerModel::meta() const { return impl_->meta; }

Motion PartnerModel::partner(const Motion& given, DuetRole given_role, const std::string& what) const {
  impl_->check_given(given, given_role, what);
  if (given.frames < 1) throw_bad_argument(what + " has no frames");
  const PartnerMeta& m = impl_->meta;
  const DuetRole role = other_role(given_role);
  // Read in the model's room (its up axis and unit), and put back into the take's.
  const Motion& shape = m.shape(given_role);
  Motion at_model = given.fps == m.fps ? given : resample(given, m.fps);
  convert_up_axis(at_model, shape.up);
  const bool units = given.unit != shape.unit && given.unit != Unit::Unknown && shape.unit != Unit::Unknown;
  if (units) convert_unit(at_model, shape.unit);
  const DancerFrames g = dancer_frames(at_model, what);
  const std::vector<float> outputs =
      impl_->run(condition_features(g, given_role == DuetRole::Lead ? 1.0f : -1.0f), g.frames, nullptr);
  Motion placed = place_partner(g, outputs.data(), m.shape(role), m.body(role), m.placement(given_role));
  if (units) convert_unit(placed, given.unit);
  convert_up_axis(placed, given.up);
  placed.unit = given.unit;
  if (given.fps == m.fps) return placed;
  // Back at the given take's rate, as many frames as it has (the last one held where the
  // resampled take ends a little sooner).
  Motion back = resample(placed, given.fps);
  Motion out = back;
  out.frames = given.frames;
  out.positions.resize(size_t(given.frames) * out.points * 3);
  for (int f = back.frames; f < given.frames; ++f)
    std::copy_n(back.at(back.frames - 1, 0), size_t(out.points) * 3, out.at(f, 0));
  out.valid.clear();
  return out;
}

struct PartnerStream::Impl {
  const PartnerModel::Impl* model = nullptr;
  DuetRole given_role = DuetRole::Lead;
  PartnerNetImpl::State state;
  std::optional<PartnerPlacer> placer;
  FacingGroups groups;          // the given dancer's, found once from the model's shape
  std::vector<float> previous;  // the last frame pushed; empty before the first
};

PartnerStream::PartnerStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PartnerStream::PartnerStream(PartnerStream&&) noexcept = default;
PartnerStream& PartnerStream::operator=(PartnerStream&&) noexcept = default;
PartnerStream::~PartnerStream() = default;

PartnerStream PartnerModel::stream(DuetRole given_role) const {
  auto impl = std::make_unique<PartnerStream::Impl>();
  impl->model = impl_.get();
  impl->given_role = given_role;
  const DuetRole role = other_role(given_role);
  impl->placer.emplace(impl_->meta.shape(role), impl_->meta.body(role), impl_->meta.placement(given_role));
  impl->groups = require_facing_groups(impl_->meta.shape(given_role), "the model's " + std::string(to_string(given_role)));
  return PartnerStream(std::move(impl));
}

std::vector<float> PartnerStream::push(const float* frame) {
  const PartnerMeta& m = impl_->model->meta;
  const Motion& shape = m.shape(impl_->given_role);
  const int values = shape.points * 3;
  // The frame before and this one: what the rates of this frame read (features are causal).
  Motion recent(impl_->previous.empty() ? 1 : 2, shape.points, m.fps);
  recent.names = shape.names;
  recent.up = shape.up;
  if (!impl_->previous.empty()) std::copy_n(impl_->previous.data(), values, recent.at(0, 0));
  std::copy_n(frame, values, recent.at(recent.frames - 1, 0));
  impl_->previous.assign(frame, frame + values);
  const DancerFrames g = dancer_frames(recent, impl_->groups);
  std::vector<float> condition = condition_features(g, impl_->given_role == DuetRole::Lead ? 1.0f : -1.0f);
  const int in = condition_dims(shape.points);
  std::vector<float> last(condition.end() - in, condition.end());
  const std::vector<float> outputs = impl_->model->run(last, 1, &impl_->state);
  std::vector<float> partner(size_t(m.shape(other_role(impl_->given_role)).points) * 3);
  impl_->placer->place(g, g.frames - 1, outputs.data(), partner.data());
  return partner;
}

Motion duet_with_partner(const PartnerModel& model, const Motion& dancer, DuetRole made, const std::string& what) {
  const Motion partner = model.partner(dancer, other_role(made), what);
  return made == DuetRole::Follow ? join_duet(dancer, partner, what, "the partner")
                                  : join_duet(partner, dancer, "the partner", what);
}

}  // namespace choreo
