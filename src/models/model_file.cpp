// Reading and writing the self-describing model file (see model_file.h for the layout).
#include "models/model_file.h"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {
namespace {

constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 * 3;

void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
uint64_t get_le(const char* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t(uint8_t(p[i])) << (8 * i);
  return v;
}

struct Header {
  uint32_t version = 0;
  uint64_t meta = 0, weights = 0, optimizer = 0;
};

// Validates magic, version and sizes against the file size.
Header parse_header(const std::string& path, const char* bytes, uint64_t available,
                    uint64_t file_size) {
  if (available < 8 || std::memcmp(bytes, kModelMagic, 8) != 0)
    throw_bad_input(path, "not a choreo model file (bad magic)");
  if (available < kHeaderBytes)
    throw_bad_input(path, fmt::format("truncated: the header needs {} bytes, file has {}",
                                      kHeaderBytes, file_size));
  Header h;
  h.version = uint32_t(get_le(bytes + 8, 4));
  if (h.version == 0 || h.version > kModelFormatVersion)
    throw_bad_input(path, fmt::format("written by format version {}, this choreo reads up to {}",
                                      h.version, kModelFormatVersion));
  h.meta = get_le(bytes + 16, 8);
  h.weights = get_le(bytes + 24, 8);
  h.optimizer = get_le(bytes + 32, 8);
  uint64_t left = file_size - kHeaderBytes;
  if (h.meta > left)
    throw_bad_input(path, fmt::format("truncated: metadata says {} bytes of metadata, file has {}",
                                      h.meta, left));
  left -= h.meta;
  if (h.weights > left)
    throw_bad_input(path, fmt::format("truncated: metadata says {} bytes of weights, file has {}",
                                      h.weights, left));
  left -= h.weights;
  if (h.optimizer > left)
    throw_bad_input(path,
                    fmt::format("truncated: metadata says {} bytes of optimizer state, file has {}",
                                h.optimizer, left));
  left -= h.optimizer;
  if (left != 0)
    throw_bad_input(path, fmt::format("byte {}: {} unexpected bytes after the optimizer state",
                                      file_size - left, left));
  return h;
}

nlohmann::json parse_meta(const std::string& path, const char* p, size_t n) {
  try {
    check_json_depth(std::string_view(p, n), path, kMaxJsonDepth, kHeaderBytes);
    nlohmann::json j = nlohmann::json::parse(p, p + n);
    if (!j.is_object() || !j.contains("family"))
      throw_at_byte(path, kHeaderBytes, "metadata is not a JSON object with a 'family' key");
    return j;
  } catch (const nlohmann::json::parse_error& e) {
    throw_at_byte(path, kHeaderBytes + (e.byte > 0 ? e.byte - 1 : 0),
                  fmt::format("metadata is not valid JSON ({})", e.what()));
  } catch (const nlohmann::json::out_of_range& e) {  // "1e30077": a number overflow, no offset
    throw_at_byte(path, kHeaderBytes, fmt::format("metadata is not valid JSON ({})", e.what()));
  }
}

}  // namespace

void write_model_file(const std::string& path, const ModelFile& file) {
  std::string meta = file.meta.dump();
  std::string header(kModelMagic, 8);
  put_u32(header, kModelFormatVersion);
  put_u32(header, 0);
  put_u64(header, meta.size());
  put_u64(header, file.weights.size());
  put_u64(header, file.optimizer.size());
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(header.data(), std::streamsize(header.size()));
    out.write(meta.data(), std::streamsize(meta.size()));
    out.write(file.weights.data(), std::streamsize(file.weights.size()));
    out.write(file.optimizer.data(), std::streamsize(file.optimizer.size()));
  });
}

ModelFile read_model_file(const std::string& path) {
  std::string bytes = read_file(path);
  Header h = parse_header(path, bytes.data(), bytes.size(), bytes.size());
  ModelFile f;
  f.meta = parse_meta(path, bytes.data() + kHeaderBytes, h.meta);
  size_t at = kHeaderBytes + h.meta;
  f.weights.assign(bytes, at, h.weights);
  f.optimizer.assign(bytes, at + h.weights, h.optimizer);
  return f;
}

ModelInfo read_model_info(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_io(path, "cannot open for reading");
  in.seekg(0, std::ios::end);
  uint64_t size = uint64_t(in.tellg());
  in.seekg(0);
  char header[kHeaderBytes];
  in.read(header, kHeaderBytes);
  Header h = parse_header(path, header, uint64_t(in.gcount()), size);
  std::string meta(h.meta, '\0');
  in.read(meta.data(), std::streamsize(h.meta));
  ModelInfo info;
  info.format_version = h.version;
  info.weight_bytes = h.weights;
  info.optimizer_bytes = h.optimizer;
  info.meta = parse_meta(path, meta.data(), meta.size());
  return info;
}

static std::string describe_model_fields(const ModelInfo& info) {
  const auto& m = info.meta;
  std::ostringstream s;
  auto str = [&](const char* key) {
    return m.contains(key) ? (m[key].is_string() ? m[key].get<std::string>() : m[key].dump())
                           : std::string("?");
  };
  s << "family:      " << str("family") << " (format version " << info.format_version
    << ", choreo " << str("choreo_version") << ")\n";
  if (m.contains("kind") && m["kind"] == "duet-partner" && m.contains("duet") && m["duet"].is_object()) {
    // A duet partner (models/partner_model.h) keeps its own block.
    const auto& d = m["duet"];
    const auto& shapes = d.value("shapes", nlohmann::json::object());
    const auto& t = d.value("training", nlohmann::json::object());
    s << "kind:        duet partner: makes the follower of a lead or the lead of a follower\n"
      << "network:     dense + LSTM, " << d.value("layers", 0) << " layers of " << d.value("hidden", 0)
      << " units\n"
      << "points:      " << shapes.value("lead", nlohmann::json::object()).value("points", 0)
      << " per dancer, " << d.value("fps", 0.0) << " fps\n"
      << "training:    " << t.value("steps", 0) << " steps on " << t.value("couples", 0)
      << " couples, loss " << t.value("loss", 0.0) << ", " << t.value("seconds", 0.0) << " s\n"
      << "weights:     " << info.weight_bytes << " bytes\n";
    return s.str();
  }
  if (m.contains("options")) {
    const auto& o = m["options"];
    std::string fam = str("family");
    const char* key = fam == "rnn" ? "rnn" : fam == "pose-ae" ? "pose_ae" : "seq_vae";
    if (o.contains(key)) s << "options:     " << o[key].dump() << "\n";
    if (o.contains("preset")) s << "preset:      " << o["preset"].get<std::string>() << "\n";
  }
  // Files written before the recipe key were trained the choreo 0.1 way.
  s << "recipe:      " << (m.contains("recipe") ? str("recipe") : std::string("v1 (choreo 0.1)"));
  const auto count = [&](const char* key) {
    return m["joints"].value(key, nlohmann::json::array()).size();
  };
  if (m.contains("body") && m["body"].is_array() && !m["body"].empty())
    s << ", body of " << m["body"].size() << " fixed bones"
      << (m.contains("joints") && m["joints"].is_object()
              ? fmt::format(", {} bend ranges, {} rigid stars", count("bends"), count("stars"))
              : std::string(" (no joint ranges: a file from before they were stored)"));
  else
    s << ", no stored body (generated frames are not projected)";
  if (m.contains("travel") && m["travel"].is_object())
    s << fmt::format(", travels (the steps of {} at gain {:.3g})",
                     [&] {
                       const int p = m["travel"].value("point", -1);
                       const auto& names = m.value("names", nlohmann::json::array());
                       return p >= 0 && p < int(names.size()) && names[p].is_string()
                                  ? names[p].get<std::string>()
                                  : std::string("the centre");
                     }(),
                     m["travel"].value("gain", 0.0));
  s << "\n";
 if (m.contains("sampling") && m["sampling"].is_object()) {
    const nlohmann::json& sm = m["sampling"];
    if (sm.contains("noise_seconds"))
      s << fmt::format("sampling:    σ scale {:.3f}, noise {:.3f} s (fitted when trained: its rollouts "
                       "move at {:.2f}× the dancer's speed, {:.2f}× its jerk)\n",
                       sm.value("sigma_scale", 0.0), sm.value("noise_seconds", 0.0),
                       sm.value("speed_ratio", 0.0), sm.value("jerk_ratio", 0.0));
    else
      s << fmt::format("sampling:    σ scale {:.3f} (fitted when trained: its rollouts move at {:.2f}× "
                       "the dancer's speed)\n",
                       sm.value("sigma_scale", 0.0), sm.value("speed_ratio", 0.0));
  }
 if (m.contains("latent_stats") && m["latent_stats"].is_object())
    s << "latent:      " << m["latent_stats"].value("active_units", 0) << " active units (std of μ "
      << "over " << m["latent_stats"].value("phrases", 0) << " training phrases > 0.01)"
      << [&] {
           const nlohmann::json* v = m.contains("options") && m["options"].contains("seq_vae")
                                         ? &m["options"]["seq_vae"]
                                         : nullptr;
           const int steps = v && v->is_object() && v->contains("refine_steps") &&
                                     v->at("refine_steps").is_number_integer()
                                 ? v->at("refine_steps").get<int>()
                                 : 0;
           return steps > 0 ? fmt::format("; a phrase's μ refined {} steps on it after the encoder", steps)
                            : std::string();
         }()
      << "\n";
  if (m.contains("points")) s << "points:      " << m["points"].dump() << " (dims " << str("dims") << ")\n";
  if (m.contains("fps")) s << "fps:         " << m["fps"].dump() << ", up " << str("up") << ", unit " << str("unit") << "\n";
  if (m.contains("pca") && !m["pca"].is_null())
    s << "pca:         " << m["pca"].value("components", 0) << " components, "
      << m["pca"].value("explained", 0.0) * 100 << " % of the variance\n";
  if (m.contains("data")) {
    const auto& d = m["data"];
    s << "data:        " << d.value("files", nlohmann::json::array()).size() << " files, "
      << d.value("frames", 0) << " frames, fingerprint " << d.value("fingerprint", "?") << "\n";
  }
  if (m.contains("training")) {
    const auto& t = m["training"];
    s << "training:    " << t.value("step", 0) << " steps, " << t.value("epoch", 0)
      << " epochs, loss " << t.value("loss", 0.0) << ", best validation loss "
      << t.value("best_val_loss", -1.0) << ", " << t.value("seconds", 0.0) << " s\n";
  }
  s << "weights:     " << info.weight_bytes << " bytes, optimizer state " << info.optimizer_bytes
    << " bytes\n";
  return s.str();
}

// The metadata is whatever the file holds: a key of the wrong type ("pca": 5) is the file's
// fault, so it is bad input, not a nlohmann exception escaping as an internal error.
std::string describe_model(const ModelInfo& info) {
  try {
    return describe_model_fields(info);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::BadInput, std::string("model metadata: ") + e.what());
  }
}

}  // namespace choreo

#include "motion/motion.h"

namespace choreo {

nlohmann::json motion_shape_to_json(const Motion& like) {
  nlohmann::json j;
  j["points"] = like.points;
  j["fps"] = like.fps;
  j["names"] = like.names;
  j["up"] = to_string(like.up);
  j["unit"] = to_string(like.unit);
  nlohmann::json edges = nlohmann::json::array();
  for (const Edge& e : like.edges) edges.push_back({e.from, e.to});
  j["edges"] = edges;
  if (like.skeleton) {
    nlohmann::json channels = nlohmann::json::array();
    for (const JointChannels& c : like.skeleton->channels)
      channels.push_back({{"rotation_order", c.rotation_order},
                          {"has_translation", c.has_translation},
                          {"names", c.names}});
    nlohmann::json offsets = nlohmann::json::array();
    for (const Vec3& o : like.skeleton->offsets) offsets.push_back({o[0], o[1], o[2]});
    j["skeleton"] = {{"parents", like.skeleton->parents}, {"offsets", offsets},
                     {"channels", channels}};
  } else {
    j["skeleton"] = nullptr;
  }
  return j;
}

namespace {
// nlohmann converts a float to int with a plain cast, undefined for 1e300: integers only.
int shape_int(const nlohmann::json& v, const std::string& path) {
  if (!v.is_number_integer() || v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX)
    throw_bad_input(path, "metadata 'shape': expected an integer, got " + v.dump());
  return int(v.get<int64_t>());
}
std::vector<int> shape_ints(const nlohmann::json& v, const std::string& path) {
  if (!v.is_array()) throw_bad_input(path, "metadata 'shape': expected an array, got " + v.dump());
  std::vector<int> out;
  for (const auto& x : v) out.push_back(shape_int(x, path));
  return out;
}
}  // namespace

Motion motion_shape_from_json(const nlohmann::json& j, const std::string& path) {
  try {
    Motion m;
    m.points = shape_int(j.at("points"), path);
    m.frames = 0;
    m.fps = j.at("fps");
    m.names = j.at("names").get<std::vector<std::string>>();
    m.up = parse_up_axis(j.at("up").get<std::string>());
    m.unit = parse_unit(j.at("unit").get<std::string>());
    for (const auto& e : j.at("edges"))
      m.edges.push_back(Edge{shape_ints(e.at(0), path), shape_ints(e.at(1), path)});
    if (!j.at("skeleton").is_null()) {
      const auto& s = j["skeleton"];
      Skeleton sk;
      sk.parents = shape_ints(s.at("parents"), path);
      for (const auto& o : s.at("offsets"))
        sk.offsets.push_back({o.at(0).get<float>(), o.at(1).get<float>(), o.at(2).get<float>()});
      for (const auto& c : s.at("channels"))
        sk.channels.push_back(JointChannels{c.at("rotation_order").get<std::string>(),
                                            c.at("has_translation").get<bool>(),
                                            c.at("names").get<std::vector<std::string>>()});
      m.skeleton = std::move(sk);
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(path, fmt::format("metadata 'shape': {}", e.what()));
  }
}

}  // namespace choreo

namespace choreo {

nlohmann::json to_json(const ModelMeta& m) {
  const TrainingRecord& t = m.training;
  nlohmann::json seed = nlohmann::json::array();
  const size_t D = size_t(m.points()) * 3;
  for (int r = 0; r < m.seed_rows; ++r)
    seed.push_back(
        std::vector<float>(m.seed_frames.begin() + r * D, m.seed_frames.begin() + (r + 1) * D));
  nlohmann::json j;
  j["format"] = "choreo-model";
  j["family"] = to_string(m.options.family);
  j["choreo_version"] = m.choreo_version;
  j["recipe"] = m.recipe;
  j["body"] = m.body.to_json();
  if (m.body.has_joints()) j["joints"] = m.body.joints_to_json();
  if (!m.placement.empty()) j["placement"] = m.placement.to_json();
  j["seed_frames"] = seed;
  if (m.travels()) {
    nlohmann::json steps = nlohmann::json::array();
    for (size_t r = 0; r * 2 < m.seed_steps.size(); ++r)
      steps.push_back({m.seed_steps[r * 2], m.seed_steps[r * 2 + 1]});
    j["travel"] = {{"point", m.travel_point}, {"gain", m.travel_gain},
                   {"max_step", m.travel_max_step}, {"seed_steps", steps}};
  }
  if (m.sigma_scale) {
    j["sampling"] = {{"sigma_scale", *m.sigma_scale}, {"speed_ratio", m.sigma_speed_ratio}};
    if (m.noise_seconds) {
      j["sampling"]["noise_seconds"] = *m.noise_seconds;
      j["sampling"]["jerk_ratio"] = m.sigma_jerk_ratio;
    }
  }
  if (m.latent_stats)
    j["latent_stats"] = {{"mean", m.latent_stats->mean},
                         {"std", m.latent_stats->std},
                         {"mu_std", m.latent_stats->mu_std},
                         {"active_units", m.latent_stats->active_units},
                         {"phrases", m.latent_stats->phrases}};
  j["options"] = to_json(m.options);
  j["pipeline"] = m.pipeline.to_json();
  j["pca"] = m.pca ? m.pca->to_json() : nlohmann::json(nullptr);
  j["shape"] = motion_shape_to_json(m.shape);
  // Flat copies of the shape for readers without a JSON schema (`choreo info`, the studio).
  j["points"] = m.points();
  j["dims"] = m.points() * 3;
  j["model_dims"] = m.model_dims();
  j["names"] = m.shape.names;
  j["fps"] = m.shape.fps;
  j["up"] = to_string(m.shape.up);
  j["unit"] = to_string(m.shape.unit);
  j["data"] = m.data;
  j["training"] = {
      {"step", t.step},
      {"total_steps", t.total_steps},
      {"steps_per_epoch", t.steps_per_epoch},
      {"epoch", t.steps_per_epoch > 0 ? double(t.step) / double(t.steps_per_epoch) : 0.0},
      {"loss", t.loss},
      {"val_loss", t.val_loss},
      {"best_val_loss", t.best_val_loss},
      {"best_step", t.best_step},
      {"seconds", t.seconds},
      {"train_windows", t.train_windows},
      {"val_windows", t.val_windows},
      {"device", t.device},
      {"threads", t.threads},
      {"threads_reason", t.threads_reason},
      {"history", t.history}};
  return j;
}

namespace {

// JSON writes NaN and infinity as null: a checkpoint kept when training diverged holds them in
// its statistics, and must still load.
template <typename T>
T real_or_nan(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<T>::quiet_NaN() : v.get<T>();
}
std::vector<float> reals_or_nan(const nlohmann::json& v) {
  std::vector<float> out;
  for (const auto& x : v.get<std::vector<nlohmann::json>>()) out.push_back(real_or_nan<float>(x));
  return out;
}

void read_fields(const nlohmann::json& j, const std::string& path, ModelMeta& m) {
  if (!j.contains("options") || !j.contains("pipeline") || !j.contains("shape"))
    throw_bad_input(path, "metadata lacks 'options', 'pipeline' or 'shape'");
  m.choreo_version = j.value("choreo_version", "?");
  m.recipe = j.value("recipe", "v1");  // files written before the key were trained the 0.1 way
  m.options = model_options_from_json(j["options"]);
  m.pipeline = PipelineState::from_json(j["pipeline"]);
  if (j.contains("pca") && !j["pca"].is_null()) m.pca = Pca::from_json(j["pca"]);
  m.shape = motion_shape_from_json(j["shape"], path);
  const int points = m.shape.points, D = points * 3;
  if (j.contains("body")) m.body = BodyModel::from_json(j["body"], points);
  if (j.contains("joints")) m.body.read_joints(j["joints"]);
  if (j.contains("placement")) m.placement = Placement::from_json(j["placement"], points);
  const int64_t model_dims = m.model_dims();
  if (j.value("model_dims", model_dims) != model_dims)
    throw_bad_input(path, fmt::format("metadata says {} model dims, the PCA/points give {}",
                                      j["model_dims"].dump(), model_dims));
  if (j.contains("seed_frames") && j["seed_frames"].is_array()) {
    for (const auto& row : j["seed_frames"]) {
      std::vector<float> r = row.get<std::vector<float>>();
      if (int(r.size()) != D)
        throw_bad_input(path,
                        fmt::format("seed_frames rows have {} values, expected {}", r.size(), D));
      m.seed_frames.insert(m.seed_frames.end(), r.begin(), r.end());
      ++m.seed_rows;
    }
  }
  if (m.travels()) {
    const nlohmann::json& t = j.value("travel", nlohmann::json());
    const auto bad = [&](const std::string& what) {
      throw_bad_input(path, fmt::format("travel {}: {}", t.dump(), what));
    };
    if (!t.is_object() || !t.contains("gain") || !t["gain"].is_number() ||
        !(t["gain"].get<double>() > 0 && t["gain"].get<double>() < 1e6))
      bad("a travelling RNN needs {\"point\": -1.., \"gain\": > 0, \"seed_steps\": [[a, b], ...]}");
    m.travel_gain = t["gain"].get<float>();
    m.travel_point = t.value("point", -1);
    m.travel_max_step = t.value("max_step", 0.0f);
    if (!(m.travel_max_step >= 0)) bad("max_step must be >= 0");
    if (m.travel_point < -1 || m.travel_point >= points)
      bad(fmt::format("point {} outside [-1, {})", m.travel_point, points));
    for (const auto& row : t.value("seed_steps", nlohmann::json::array())) {
      if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number())
        bad(fmt::format("seed_steps rows must be [a, b], got {}", row.dump()));
      m.seed_steps.push_back(row[0].get<float>());
      m.seed_steps.push_back(row[1].get<float>());
    }
    if (m.seed_rows == 0) m.seed_steps.clear();  // no seed frames to walk from (a trimmed file)
    if (int(m.seed_steps.size() / 2) != m.seed_rows)
      bad(fmt::format("{} seed_steps rows for {} seed frames", m.seed_steps.size() / 2, m.seed_rows));
  }
  if (j.contains("sampling")) {
    const nlohmann::json& s = j["sampling"];
    auto in = [&](const char* key, double hi) {
      return s[key].is_number() && s[key].get<double>() >= 0 && s[key].get<double>() <= hi;
    };
    if (!s.is_object() || !s.contains("sigma_scale") || !in("sigma_scale", 100) ||
        (s.contains("noise_seconds") && !in("noise_seconds", 3600)))
      throw_bad_input(path, fmt::format("sampling {}: expected {{\"sigma_scale\": 0..100, "
                                        "\"speed_ratio\": ..., \"noise_seconds\": 0..3600 (optional)}}",
                                        s.dump()));
    m.sigma_scale = s["sigma_scale"].get<float>();
    m.sigma_speed_ratio = s.value("speed_ratio", 0.0);
    if (s.contains("noise_seconds")) {
      m.noise_seconds = s["noise_seconds"].get<float>();
      m.sigma_jerk_ratio = s.value("jerk_ratio", 0.0);
    }
  }
  if (m.options.family == Family::SeqVae && j.contains("latent_stats") &&
      j["latent_stats"].is_object()) {
    const nlohmann::json& ls = j["latent_stats"];
    const size_t Z = size_t(m.options.seq_vae.latent);
    LatentStats s;
    s.mean = reals_or_nan(ls.at("mean"));
    s.std = reals_or_nan(ls.at("std"));
    s.mu_std = ls.contains("mu_std") ? reals_or_nan(ls["mu_std"]) : s.std;
    s.active_units = ls.value("active_units", 0);
    s.phrases = ls.value("phrases", 0LL);
    if (s.mean.size() != Z || s.std.size() != Z || s.mu_std.size() != Z)
      throw_bad_input(path,
                      fmt::format("latent_stats: wrong size (the latent space has {} units)", Z));
    m.latent_stats = std::move(s);
  }
  if (j.contains("data") && j["data"].is_object()) m.data = j["data"];
  if (j.contains("training") && j["training"].is_object()) {
    const nlohmann::json& t = j["training"];
    auto real = [&](const char* key, double fallback) {
      return t.contains(key) ? real_or_nan<double>(t[key]) : fallback;
    };
    TrainingRecord& r = m.training;
    r.step = t.value("step", 0LL);
    r.total_steps = t.value("total_steps", 0LL);
    r.steps_per_epoch = t.value("steps_per_epoch", 0LL);
    r.loss = real("loss", 0.0);
    r.val_loss = real("val_loss", -1.0);
    r.best_val_loss = real("best_val_loss", -1.0);
    r.best_step = t.value("best_step", 0LL);
    r.seconds = real("seconds", 0.0);
    r.train_windows = t.value("train_windows", 0LL);
    r.val_windows = t.value("val_windows", 0LL);
    r.device = t.value("device", "");
    r.threads = t.value("threads", 0);
    r.threads_reason = t.value("threads_reason", "");
    r.history = t.value("history", nlohmann::json::array());
  }
}

}  // namespace

ModelMeta model_meta_from_json(const nlohmann::json& j, const std::string& path) {
  if (j.is_object() && j.contains("kind") && j["kind"] == "duet-partner")
    throw_bad_input(path, "a duet partner model (choreo train duet): it makes a partner, with "
                          "choreo generate --model M --partner TAKE --role lead|follow");
  ModelMeta m;
  try {
    read_fields(j, path, m);
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(path, fmt::format("bad metadata: {}", e.what()));
  } catch (const Error& e) {
    // The option, pipeline and body readers do not know the file: name it once.
    std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;
    throw Error(e.kind(), fmt::format("{}: {}", path, what));
  }
  return m;
}

}  // namespace choreo
