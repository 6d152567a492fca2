// `choreo vary --model VAE --input FILE [--start F] [--frames N] --sigma s --count K
// [--sweep 0,0.5,1,2,4] --out OUT`: σ-variations of a real phrase (src/generate/vae_vary.h),
// each in the same room as its source frames.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>

#include "cli/character_flags.h"
#include "cli/commands.h"
#include "cli/output_flags.h"
#include "cli/read_flags.h"
#include "edit/stitch.h"
#include "generate/sampling_controls.h"
#include "generate/take_output.h"
#include "generate/vae_vary.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

void register_vary(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "vary", "Variations of a phrase with a sequence-VAE model: encode, add σ noise, decode");
  struct Args {
    std::string model, input, out, format = "npy", device = "cpu", joints;
    int start = 0, frames = 0;
    VaryOptions vary;
    std::vector<float> sweep;
    ReadOptions read;
    CharacterFlags character;
    bool clean_feet = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--model", args->model, "A seq-vae model file")->required();
  cmd->add_option("--input", args->input, "The take holding the phrase")->required();
  cmd->add_option("--start", args->start, "First frame of the phrase")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames", args->frames,
                  "Frames to vary (0 = the model's phrase length; longer inputs are varied "
                  "window by window with cross-fades)")
      ->capture_default_str();
  cmd->add_option("--sigma", args->vary.sigma, "Noise scale added to the latent point")->capture_default_str();
  cmd->add_option("--count", args->vary.count, "Variations (per σ with --sweep)")->capture_default_str();
  cmd->add_option("--seed", args->vary.seed, "Variation k uses seed + k")->capture_default_str();
  cmd->add_option("--overlap", args->vary.overlap, "Cross-faded frames between windows (-1 = l/4)")
      ->capture_default_str();
  cmd->add_flag("--free-body", [args](int64_t n) { args->vary.keep_body = n == 0; },
                "Keep the decoder's raw positions (default: every frame on the dancer's bone lengths)");
  cmd->add_option("--joints", args->joints,
                  "Vary only this body region (groups such as arms, left-arm, legs, head, upper, or "
                  "joint names, comma-separated; see `choreo fill --help`): every other joint keeps "
                  "the input's motion");
  cmd->add_option("--sweep", args->sweep, "Comma-separated σ values: variations for each")->delimiter(',');
  add_take_output_flags(cmd, args->out, args->format, args->device);
  add_rig_flags(cmd, args->character);
  add_clean_feet_flag(cmd, args->clean_feet);
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    std::vector<float> sigmas = args->sweep.empty() ? std::vector<float>{args->vary.sigma} : args->sweep;
    for (float s : sigmas) check_control(kSigma, s);  // before the model loads
    const Model model = Model::load(args->model, args->device);
    if (args->clean_feet) require_feet(model.like(), args->model);
    const Motion source = read_motion(args->input, args->read);
    std::vector<int> region;
    if (!args->joints.empty()) region = resolve_region(source, args->joints);
    std::vector<Motion> takes;
    std::vector<GeneratedTakeRecord> settings;
    // Encoded (and refined) once; each σ of a sweep only decodes, as the studio's slider does.
    const PhraseEncoding phrase =
        encode_phrase(model, source, args->start, args->frames, args->vary.overlap);
    for (float s : sigmas) {
      VaryOptions o = args->vary;
      o.sigma = s;
      auto v = vary_encoded(model, phrase, o);
      for (int k = 0; k < int(v.size()); ++k) {
        takes.push_back(region.empty() ? std::move(v[k]) : attach_region(v[k], source, args->start, region));
        GeneratedTakeRecord r;
        r.kind = TakeKind::Vary;
        r.model = std::filesystem::absolute(args->model).string();
        r.seed = o.seed + uint64_t(k);
        r.sigma = s;
        r.source = std::filesystem::absolute(args->input).string();
        r.start = args->start;
        if (!args->joints.empty()) r.extra["joints"] = args->joints;
        settings.push_back(std::move(r));
      }
    }
    if (args->clean_feet) clean_takes_feet(takes, settings, args->model);
    auto paths = write_takes(args->out, args->format, takes, settings,
                             character_options(args->character));
    fmt::print("{} variation(s) of frames [{}, {}) at sigma {}: {}\n", takes.size(), args->start,
               args->start + takes.front().frames, fmt::join(sigmas, ","), paths.front());
  });
}

}  // namespace choreo::cli
