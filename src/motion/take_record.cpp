#include "motion/take_record.h"

#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <utility>

#include "motion/error.h"
#include "motion/json_io.h"

namespace choreo {

namespace {

namespace fs = std::filesystem;

struct KindWord {
  TakeKind kind;
  std::string_view word;
};

// The vocabulary, then the words of files written before it.
constexpr std::array<KindWord, 9> kKindWords{{{TakeKind::Continue, "continue"},
                                              {TakeKind::Vary, "vary"},
                                              {TakeKind::Sample, "sample"},
                                              {TakeKind::Fill, "fill"},
                                              {TakeKind::LatentPath, "latent-path"},
                                              {TakeKind::Perturb, "perturb"},
                                              {TakeKind::Piece, "piece"},
                                              {TakeKind::Partner, "duet-partner"},
                                              {TakeKind::Duet, "duet"}}};
constexpr std::array<KindWord, 3> kOldKindWords{
    {{TakeKind::Continue, "rnn"}, {TakeKind::Vary, "vae-vary"}, {TakeKind::Sample, "vae-sample"}}};

// The keys the record's own fields are written under; every other key is extra.
constexpr std::array<std::string_view, 10> kFieldKeys{
    "kind", "model", "seed", "sigma", "temperature", "source", "start", "frames", "fps", "file"};

bool is_field_key(const std::string& key) {
  for (std::string_view k : kFieldKeys)
    if (k == key) return true;
  return false;
}

}  // namespace

std::string_view to_string(TakeKind kind) {
  for (const KindWord& w : kKindWords)
    if (w.kind == kind) return w.word;
  return "?";
}

TakeKind parse_take_kind(std::string_view word) {
  for (const KindWord& w : kKindWords)
    if (w.word == word) return w.kind;
  for (const KindWord& w : kOldKindWords)
    if (w.word == word) return w.kind;
  std::string expected;
  for (const KindWord& w : kKindWords)
    expected += (expected.empty() ? "" : ", ") + std::string(w.word);
  throw_bad_argument(fmt::format("kind '{}': expected {}", word, expected));
}

nlohmann::json GeneratedTakeRecord::to_json() const {
  nlohmann::json j = extra.is_object() ? extra : nlohmann::json::object();
  if (kind) j["kind"] = std::string(to_string(*kind));
  if (!model.empty()) j["model"] = model;
  if (seed) j["seed"] = *seed;
  if (sigma) j["sigma"] = as_written(*sigma);
  if (temperature) j["temperature"] = as_written(*temperature);
  if (!source.empty()) j["source"] = source;
  if (start) j["start"] = *start;
  if (frames) j["frames"] = *frames;
  if (fps) j["fps"] = as_written(*fps);
  if (!file.empty()) j["file"] = file;
  return j;
}

GeneratedTakeRecord GeneratedTakeRecord::from_json(const nlohmann::json& j,
                                                   const std::string& where) {
  if (!j.is_object()) throw_bad_input(where, "a take's record must be a JSON object");
  GeneratedTakeRecord r;
  auto bad = [&](const char* key, const char* expected) {
    throw_bad_input(where, fmt::format("\"{}\": expected {}, got {}", key, expected,
                                       j.contains(key) ? j.at(key).dump() : "nothing"));
  };
  // null is how files before the record said "none" ("source": null for a sample).
  auto present = [&](const char* key) { return j.contains(key) && !j.at(key).is_null(); };
  auto text = [&](const char* key, std::string& out) {
    if (!present(key)) return;
    if (!j.at(key).is_string()) bad(key, "a string");
    out = j.at(key).get<std::string>();
  };
  auto number = [&](const char* key, std::optional<float>& out) {
    if (!present(key)) return;
    if (!j.at(key).is_number()) bad(key, "a number");
    out = j.at(key).get<float>();
  };
  auto whole = [&](const char* key, std::optional<int>& out) {
    if (!present(key)) return;
    if (!j.at(key).is_number_integer()) bad(key, "a whole number");
    out = j.at(key).get<int>();
  };
  if (present("kind")) {
    if (!j.at("kind").is_string()) bad("kind", "a string naming what made the take");
    try {
      r.kind = parse_take_kind(j.at("kind").get<std::string>());
    } catch (const Error& e) {
      throw_bad_input(where, e.what());
    }
  }
  text("model", r.model);
  if (present("seed")) {
    const nlohmann::json& s = j.at("seed");
    if (!s.is_number_integer() || (!s.is_number_unsigned() && s.get<int64_t>() < 0))
      bad("seed", "a whole number >= 0");
    r.seed = j.at("seed").get<uint64_t>();
  }
  number("sigma", r.sigma);
  number("temperature", r.temperature);
  text("source", r.source);
  whole("start", r.start);
  whole("frames", r.frames);
  number("fps", r.fps);
  text("file", r.file);
  for (const auto& [key, value] : j.items())
    if (!is_field_key(key)) r.extra[key] = value;
  return r;
}

const GeneratedTakeRecord* TakeIndex::find(const std::string& file) const {
  for (const GeneratedTakeRecord& r : takes)
    if (r.file == file) return &r;
  return nullptr;
}

std::string encode_take_index(const TakeIndex& index) {
  nlohmann::json j;
  if (index.shape) j["shape"] = motion_to_json(*index.shape);
  j["takes"] = nlohmann::json::array();
  for (const GeneratedTakeRecord& r : index.takes) j["takes"].push_back(r.to_json());
  // A point name that is not UTF-8 must not make the index unwritable.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

TakeIndex parse_take_index(const std::string& text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(path, fmt::format("not valid JSON ({})", e.what()));
  }
  if (!j.is_object()) throw_bad_input(path, "expected a JSON object with \"takes\"");
  TakeIndex index;
  if (j.contains("shape") && !j["shape"].is_null())
    index.shape = motion_from_json(j["shape"], path + ": shape");
  if (!j.contains("takes")) return index;
  if (!j["takes"].is_array()) throw_bad_input(path, "\"takes\": expected an array of take records");
  for (size_t k = 0; k < j["takes"].size(); ++k)
    index.takes.push_back(
        GeneratedTakeRecord::from_json(j["takes"][k], fmt::format("{}: takes[{}]", path, k)));
  return index;
}

std::string take_index_path(const std::string& take_path) {
  const fs::path dir = fs::path(take_path).parent_path();
  return ((dir.empty() ? fs::path(".") : dir) / "takes.json").string();
}

}  // namespace choreo
