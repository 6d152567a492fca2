// `choreo latent encode|decode|perturb|interpolate|project`: the pose autoencoder's latent space
// (src/generate/latent_paths.h). Trajectories are written as NPY (or CSV when the name ends in
// .csv) of shape (frames, latent), beside NAME.2d.npy (the 2-D PCA projection) and
// NAME.plane.json (that plane, for `decode --plane` of 2-D drawings).
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "generate/latent_paths.h"
#include "generate/sampling_controls.h"
#include "generate/vae_vary.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

namespace {
namespace fs = std::filesystem;

std::string with_suffix(const std::string& out, const std::string& suffix) {
  fs::path p(out);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

void write_trajectory(const std::string& out, const LatentTrajectory& t) {
  write_path_file(out, t.codes, t.frames, t.latent);
  write_path_file(with_suffix(out, ".2d") + (fs::path(out).extension() == ".csv" ? ".csv" : ".npy"),
                  t.projected, t.frames, 2);
  write_file_atomically(with_suffix(out, ".plane.json"), t.plane.to_json() + "\n");
}

Motion read_range(const std::string& file, int start, int frames, const ReadOptions& read) {
  Motion m = read_motion(file, read);
  const int end = frames > 0 ? start + frames : m.frames;
  if (start < 0 || end > m.frames || start >= end)
    throw_bad_argument(fmt::format("{}: frames [{}, {}) are outside its {} frames", file, start, end, m.frames));
  return m.slice(start, end);
}

}  // namespace

void register_latent(CLI::App& app) {
  auto* latent = app.add_subcommand("latent", "Explore a pose autoencoder's latent space");
  latent->require_subcommand(1);
  struct Args {
    std::string model, input, out, path, plane, vae, from, to, device = "cpu";
    int start = 0, frames = 0, from_frame = 0, to_frame = 0;
    double duration = 0.0;
    float sigma = 0.0f;
    Perturbation perturb;
    bool takes = false, sample = false;
    uint64_t seed = 0;
    ReadOptions read;
  };
  auto args = std::make_shared<Args>();
  auto common = [&](CLI::App* c) {
    c->add_option("--model", args->model, "A pose-ae model file")->required();
    c->add_option("--out", args->out, "Output file")->required();
    c->add_option("--device", args->device, "cpu or cuda")->capture_default_str();
    add_read_flags(c, args->read);
  };

  auto* enc = latent->add_subcommand("encode", "A take's trajectory in latent space (+ 2-D PCA projection)");
  common(enc);
  enc->add_option("--input", args->input, "The take")->required();
  enc->add_option("--start", args->start, "First frame")->capture_default_str();
  enc->add_option("--frames", args->frames, "Frames (0 = to the end)")->capture_default_str();
  enc->callback([args] {
    const Model ae = Model::load(args->model, args->device);
    auto t = encode_trajectory(ae, read_range(args->input, args->start, args->frames, args->read));
    write_trajectory(args->out, t);
    fmt::print("encoded {} frames into {} latent dims: {}\n", t.frames, t.latent, args->out);
  });

  auto* dec = latent->add_subcommand("decode", "A dance from a path of latent (or 2-D plane) points");
  common(dec);
  dec->add_option("--path", args->path, "NPY or CSV of points (rows, latent) or (rows, 2) with --plane")->required();
  dec->add_option("--plane", args->plane, "A .plane.json from `latent encode`: the path is 2-D in it");
  dec->add_option("--duration", args->duration,
                  "Seconds the path lasts (default: one point per frame at the model's fps)")
      ->capture_default_str();
  dec->callback([args] {
    const Model ae = Model::load(args->model, args->device);
    int rows = 0, dims = 0;
    const std::vector<float> pts = read_path_file(args->path, &rows, &dims);
    std::optional<LatentPlane> plane;
    // The checks here name the files; decode_drawn_path repeats them without names.
    if (!args->plane.empty()) {
      plane = LatentPlane::from_json(read_file(args->plane), args->plane);
      if (plane->latent != ae.latent())
        throw_bad_input(args->plane, fmt::format("the plane is {}-D, the model's latent space is {}-D", plane->latent, ae.latent()));
      if (dims != 2)
        throw_bad_input(args->path, fmt::format("rows have {} values, expected 2 (points in the --plane)", dims));
    } else if (dims != ae.latent()) {
      throw_bad_input(args->path, fmt::format("rows have {} values, expected {} (the model's latent size), or 2 with --plane",
                                              dims, ae.latent()));
    }
    const float fps = ae.like().fps;
    const int frames = args->duration > 0 ? std::max(1, int(std::lround(args->duration * fps)) + 1) : rows;
    Motion m = decode_drawn_path(ae, pts, rows, dims, frames, plane ? &*plane : nullptr);
    write_motion(args->out, m);
    fmt::print("decoded a path of {} points into {} frames at {:g} fps: {}\n", rows, frames, fps, args->out);
  });

  auto* per = latent->add_subcommand("perturb", "The paper's sinusoidal perturbation of a take's trajectory");
  common(per);
  per->add_option("--input", args->input, "The take")->required();
  per->add_option("--start", args->start, "First frame")->capture_default_str();
  per->add_option("--frames", args->frames, "Frames (0 = to the end)")->capture_default_str();
  per->add_option("--amplitude", args->perturb.amplitude, "a, latent units")->required();
  per->add_option("--frequency", args->perturb.frequency, "f, Hz")->capture_default_str();
  per->add_option("--dims", args->perturb.dims, "Perturbed dimensions (default all)")->delimiter(',');
  per->add_option("--seed", args->perturb.seed, "Seeds the phases φ_d")->capture_default_str();
  per->callback([args] {
    const Model ae = Model::load(args->model, args->device);
    auto t = encode_trajectory(ae, read_range(args->input, args->start, args->frames, args->read));
    auto codes = perturb_trajectory(t.codes, t.frames, t.latent, args->perturb, ae.like().fps);
    write_motion(args->out, decode_trajectory(ae, codes, t.frames, &t.transforms));
    fmt::print("perturbed {} frames (a {:g}, f {:g} Hz): {}\n", t.frames, args->perturb.amplitude,
               args->perturb.frequency, args->out);
  });

  auto* inter = latent->add_subcommand("interpolate", "Between two poses, or (--takes) two takes");
  common(inter);
  inter->add_option("--from", args->from, "First take")->required();
  inter->add_option("--to", args->to, "Second take")->required();
  inter->add_option("--from-frame", args->from_frame, "Pose of the first take")->capture_default_str();
  inter->add_option("--to-frame", args->to_frame, "Pose of the second take")->capture_default_str();
  inter->add_option("--frames", args->frames, "Frames of the interpolation (poses; default 35)")->capture_default_str();
  inter->add_flag("--takes", args->takes, "Cross-fade the two takes' trajectories frame by frame");
  inter->callback([args] {
    const Model ae = Model::load(args->model, args->device);
    const int Z = ae.latent();
    if (args->takes) {
      auto a = encode_trajectory(ae, read_motion(args->from, args->read));
      auto b = encode_trajectory(ae, read_motion(args->to, args->read));
      const int n = std::min(a.frames, b.frames);
      std::vector<float> codes(size_t(n) * Z);
      for (int t = 0; t < n; ++t) {
        const float w = n == 1 ? 0.0f : float(t) / float(n - 1);
        for (int d = 0; d < Z; ++d)
          codes[size_t(t) * Z + d] = (1 - w) * a.codes[size_t(t) * Z + d] + w * b.codes[size_t(t) * Z + d];
      }
      write_motion(args->out, decode_trajectory(ae, codes, n, &a.transforms));
      fmt::print("cross-faded {} frames of two takes: {}\n", n, args->out);
      return;
    }
    auto a = encode_trajectory(ae, read_range(args->from, args->from_frame, 1, args->read));
    auto b = encode_trajectory(ae, read_range(args->to, args->to_frame, 1, args->read));
    const int n = args->frames > 0 ? args->frames : 35;
    write_motion(args->out, decode_trajectory(ae, interpolate_codes(a.codes, b.codes, Z, n), n, nullptr));
    fmt::print("interpolated two poses over {} frames: {}\n", n, args->out);
  });

  auto* proj = latent->add_subcommand(
      "project", "A VAE phrase (sampled, or a variation of --input) as a pose-AE trajectory");
  common(proj);
  proj->add_option("--vae", args->vae, "A seq-vae model file")->required();
  proj->add_option("--input", args->input, "Vary this take's phrase (default: sample one)");
  proj->add_option("--start", args->start, "First frame of the phrase")->capture_default_str();
  proj->add_option("--sigma", args->sigma, "Noise (variation) or z's standard deviation (sample)")
      ->capture_default_str();
  proj->add_option("--seed", args->seed, "Noise seed")->capture_default_str();
  proj->add_option("--plane", args->plane, "Project in this .plane.json instead of the phrase's own plane");
  proj->callback([args] {
    check_control(kSigma, args->sigma);  // before the models load
    const Model ae = Model::load(args->model, args->device);
    const Model vae = Model::load(args->vae, args->device);
    Motion phrase;
    if (args->input.empty()) {
      phrase = sample_phrases(vae, 1, args->sigma > 0 ? args->sigma : 1.0f, args->seed).front();
    } else {
      VaryOptions o;
      o.sigma = args->sigma;
      o.seed = args->seed;
      phrase = vary_phrase(vae, read_motion(args->input, args->read), args->start, 0, o).front();
    }
    auto t = project_into_pose_space(ae, phrase);
    if (!args->plane.empty()) {
      t.plane = LatentPlane::from_json(read_file(args->plane), args->plane);
      if (t.plane.latent != t.latent)
        throw_bad_input(args->plane, fmt::format("the plane is {}-D, the model's latent space is {}-D", t.plane.latent, t.latent));
      t.projected = project_to_plane(t.plane, t.codes, t.frames);
    }
    write_trajectory(args->out, t);
    fmt::print("projected a {}-frame VAE phrase into the pose space: {}\n", t.frames, args->out);
  });
}

}  // namespace choreo::cli
