// `choreo eval-motion GENERATED... --reference REAL... [--source FILE [--start F]] [--json]`:
// how good generated motion is (src/eval/motion_metrics.h). A generated file that sits beside a
// takes.json (what generate/vary/sample write) gets its source phrase and start frame, and its
// frame rate, from there unless --source is given.
#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "duet/duet_measures.h"
#include "duet/duet_take.h"
#include "eval/discriminate.h"
#include "eval/motion_metrics.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"
#include "motion/take_record.h"

namespace choreo::cli {

namespace {
namespace fs = std::filesystem;

// The takes.json record describing `file`, if there is one.
std::optional<GeneratedTakeRecord> takes_entry(const std::string& file) {
  const std::string index = take_index_path(file);
  if (!fs::exists(index)) return std::nullopt;
  const TakeIndex t = parse_take_index(read_file(index), index);
  const GeneratedTakeRecord* r = t.find(fs::path(file).filename().string());
  return r ? std::optional<GeneratedTakeRecord>(*r) : std::nullopt;
}

std::string num(const nlohmann::json& v) {
  return v.is_null() ? std::string("-") : fmt::format("{:.4g}", v.get<double>());
}

// --discriminate: the classifier two-sample test (eval/discriminate.h).
template <typename Args>
void discriminate_takes(const Args& a) {
  std::vector<Motion> gen, ref;
  for (const auto& f : expand_motion_paths(a.generated)) gen.push_back(read_motion(f, a.read));
  for (const auto& f : expand_motion_paths(a.reference)) ref.push_back(read_motion(f, a.read));
  std::vector<const Motion*> g, r;
  for (const Motion& m : gen) g.push_back(&m);
  for (const Motion& m : ref) r.push_back(&m);
  const Discrimination d = discriminate(g, r);
  nlohmann::json kinds = nlohmann::json::array(), points = nlohmann::json::array();
  for (const auto& k : d.kinds) kinds.push_back({{"name", k.name}, {"drop", k.drop}});
  for (const auto& p : d.points) points.push_back({{"name", p.name}, {"drop", p.drop}});
  const nlohmann::json j = {{"accuracy", d.accuracy},
                            {"real_vs_real", d.real_vs_real ? nlohmann::json(*d.real_vs_real) : nlohmann::json(nullptr)},
                            {"generated_takes", gen.size()},
                            {"real_takes", ref.size()},
                            {"generated_windows", d.generated_windows},
                            {"real_windows", d.real_windows},
                            {"kinds", kinds},
                            {"points", points}};
  if (a.json) {
    fmt::print("{}\n", j.dump(2));
    return;
  }
  fmt::print("classifier two-sample test, 1-s windows held out by take ({} generated from {} takes, {} real from {}):\n",
             d.generated_windows, gen.size(), d.real_windows, ref.size());
  fmt::print("  accuracy {:.3f} (0.5: it cannot tell them apart; two halves of the real takes: {})\n", d.accuracy,
             num(j["real_vs_real"]));
  std::string give;
  for (const auto& k : d.kinds) give += fmt::format("{}{} {:+.3f}", give.empty() ? "" : ", ", k.name, -k.drop);
  fmt::print("  shuffling each kind of feature changes it by: {}\n", give);
  give.clear();
  for (const auto& p : d.points) give += fmt::format("{}{} {:+.3f}", give.empty() ? "" : ", ", p.name, -p.drop);
  fmt::print("  the points that give most away: {}\n", give);
}

// --duet: every take a couple (duet/duet_measures.h).
template <typename Args>
void evaluate_duets(const Args& a) {
  auto read_couple = [&](const std::string& path) {
    const DuetPair pair = split_duet(read_motion(path, a.read), path);
    return duet_frames(pair.lead, pair.follow);
  };
  namespace fs = std::filesystem;
  const std::string real_path = a.source.empty() ? std::string() : fs::weakly_canonical(a.source).string();
  std::vector<DuetFrames> others;  // the reference couples but the --source one
  nlohmann::json ref_measures = nlohmann::json::array();
  for (const auto& f : expand_motion_paths(a.reference)) {
    DuetFrames r = read_couple(f);
    ref_measures.push_back(to_json(duet_measures(r)));
    if (fs::weakly_canonical(f).string() != real_path) others.push_back(std::move(r));
  }
  nlohmann::json mean = nlohmann::json::object();
  for (const char* key : {"distance", "bearing_deg", "facing_deg", "hand_hold", "clash", "coupling"}) {
    double sum = 0;
    int n = 0;
    for (const auto& m : ref_measures)
      if (!m[key].is_null()) sum += m[key].get<double>(), ++n;
    mean[key] = n ? nlohmann::json(sum / n) : nlohmann::json(nullptr);
  }
  std::optional<DuetFrames> real;
  if (!a.source.empty()) real = read_couple(a.source);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& f : expand_motion_paths(a.generated)) {
    const DuetFrames g = read_couple(f);
    nlohmann::json j = to_json(duet_measures(g));
    j["file"] = f;
    j["reference"] = mean;
    if (real) {
      j["placement_error"] = to_json(placement_error(g, *real));
      // The uncoordinated baseline: the followers of the other couples, each laid beside this
      // lead as she stood beside her own.
      PlacementError base;
      for (const DuetFrames& r : others) {
        const PlacementError e = placement_error(r, *real);
        base.position += e.position / double(others.size()), base.facing_deg += e.facing_deg / double(others.size());
      }
      if (!others.empty()) j["uncoordinated_error"] = to_json(base);
    }
    out.push_back(j);
  }
  if (a.json) {
    fmt::print("{}\n", out.dump(2));
    return;
  }
  fmt::print("reference: {} couple(s)\n", ref_measures.size());
  for (const auto& j : out) {
    const auto& r = j["reference"];
    fmt::print("{}\n", j["file"].get<std::string>());
    fmt::print("  partner distance {} (real {})   bearing {}° (real {}°)   facing {}° (real {}°)\n",
               num(j["distance"]), num(r["distance"]), num(j["bearing_deg"]), num(r["bearing_deg"]),
               num(j["facing_deg"]), num(r["facing_deg"]));
    fmt::print("  hands within reach {} (real {})   torsos clashing {} (real {})   coupling {} (real {})\n",
               num(j["hand_hold"]), num(r["hand_hold"]), num(j["clash"]), num(r["clash"]),
               num(j["coupling"]), num(r["coupling"]));
    if (j.contains("placement_error")) {
      const auto& e = j["placement_error"];
      const nlohmann::json u = j.value("uncoordinated_error", nlohmann::json::object());
      fmt::print("  placement off the real couple's by {} (another take's follower: {}), facing by {}° "
                 "(another's: {}°)\n",
                 num(e["position"]), u.empty() ? "-" : num(u["position"]), num(e["facing_deg"]),
                 u.empty() ? "-" : num(u["facing_deg"]));
    }
  }
}

}  // namespace

void register_eval_motion(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval-motion",
      "Measure generated motion against real takes: bone-length spread (warping), speed/"
      "acceleration/jerk ratios, stagnation, distance to the source phrase, diversity, FID_k, "
      "foot skating, physical foot contact (PFC)");
  struct Args {
    std::vector<std::string> generated, reference;
    std::string source;
    int start = 0;
    bool json = false, duet = false, discriminate = false;
    ReadOptions read;
    MotionEvalOptions eval;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("generated", args->generated, "Generated takes (files or directories)")
      ->required();
  cmd->add_option("--reference", args->reference, "Real takes to compare with (files or dirs)")
      ->required();
  cmd->add_option("--source", args->source,
                  "The phrase the takes vary (default: each take's takes.json entry, if any)");
  cmd->add_option("--start", args->start, "First frame of the phrase in --source")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", args->json, "Print a JSON array, one object per generated file");
  cmd->add_flag("--discriminate", args->discriminate,
                "A classifier two-sample test: how often a small classifier, trained on other takes, "
                "tells 1-s windows of the generated takes from the reference's (0.5: chance), beside "
                "the same test between two halves of the reference, and what gives the fakes away");
  cmd->add_flag("--duet", args->duet,
                "The takes are couples (duet takes): where the follower stands in the lead's frame, "
                "facing, hands within reach, clashes and coupling, beside the reference couples'; "
                "with --source (the real couple of the same dancer), how far the placement is off, "
                "beside the real followers of the other reference couples laid beside it");
  cmd->add_option("--stagnation-fraction", args->eval.stagnation_fraction,
                  "A frame is stagnant below this fraction of the reference's median speed")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    if (args->duet) return evaluate_duets(*args);
    if (args->discriminate) return discriminate_takes(*args);
    std::vector<Motion> refs;
    for (const auto& f : expand_motion_paths(args->reference)) refs.push_back(read_motion(f, args->read));
    std::vector<const Motion*> ref_ptrs;
    for (auto& r : refs) ref_ptrs.push_back(&r);
    const ReferenceStats ref = reference_stats(ref_ptrs, args->eval);

    const auto files = expand_motion_paths(args->generated);
    std::vector<Motion> gen;
    std::vector<std::optional<GeneratedTakeRecord>> entries;
    for (const auto& f : files) {
      std::optional<GeneratedTakeRecord> entry = takes_entry(f);
      ReadOptions read = args->read;
      if (read.fps <= 0 && entry && entry->fps) read.fps = *entry->fps;
      gen.push_back(read_motion(f, read));
      entries.push_back(entry);
    }
    std::optional<Motion> shared_source;
    if (!args->source.empty()) shared_source = read_motion(args->source, args->read);
    std::map<std::string, Motion> sources;  // takes.json sources, read once each

    std::optional<double> div, pose_div;
    if (gen.size() >= 2) {
      std::vector<const Motion*> ptrs;
      for (auto& g : gen) ptrs.push_back(&g);
      div = diversity(ptrs);
      pose_div = diversity(ptrs, /*poses_only=*/true);
    }
    nlohmann::json out = nlohmann::json::array();
    for (size_t i = 0; i < gen.size(); ++i) {
      MotionEvaluation e = evaluate_motion(gen[i], ref);
      e.diversity = div;
      e.pose_diversity = pose_div;
      std::string source_path;
      if (shared_source) {
        e.distance_to_source = distance_to_source(gen[i], *shared_source, args->start);
        source_path = args->source;
      } else if (entries[i] && !entries[i]->source.empty()) {
        source_path = entries[i]->source;
        if (!sources.count(source_path)) sources.emplace(source_path, read_motion(source_path, args->read));
        e.distance_to_source =
            distance_to_source(gen[i], sources.at(source_path), entries[i]->start.value_or(0));
      }
      nlohmann::json j = to_json(e);
      j["file"] = files[i];
      j["source"] = source_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(source_path);
      out.push_back(j);
    }
    if (args->json) {
      fmt::print("{}\n", out.dump(2));
      return;
    }
    fmt::print("reference: {} take(s), {} frames, {} edges, {} feet\n", refs.size(),
               ref.stats.frames, ref.edges.size(), ref.feet.size());
    for (const auto& j : out) {
      fmt::print("{}\n", j["file"].get<std::string>());
      fmt::print("  bone spread {} (ratio {}, frames with a bone 1.5x off {})   stagnation {}\n",
                 num(j["bone_length_spread"]), num(j["bone_length_spread_ratio"]),
                 num(j["bone_off_fraction"]), num(j["stagnation"]));
      fmt::print("  frames with a joint bent beyond the reference's range {}\n",
                 num(j["joint_off_fraction"]));
      fmt::print("  fid_k {} (real vs real {}, ratio {})\n", num(j["fid_k"]),
                 num(j["fid_k_baseline"]), num(j["fid_k_ratio"]));
      fmt::print("  speed ratio {}   acceleration ratio {}   jerk ratio {}\n", num(j["speed_ratio"]),
                 num(j["acceleration_ratio"]), num(j["jerk_ratio"]));
      fmt::print("  distance to source {}   diversity {} (as poses {})\n", num(j["distance_to_source"]),
                 num(j["diversity"]), num(j["pose_diversity"]));
      fmt::print("  foot skating {} (real {}, ratio {})   physical foot contact (PFC) {} (real {}, ratio {})\n",
                 num(j["foot_skating"]), num(j["foot_skating_reference"]), num(j["foot_skating_ratio"]),
                 num(j["pfc"]), num(j["pfc_reference"]), num(j["pfc_ratio"]));
    }
  });
}

}  // namespace choreo::cli
