// `choreo eval --model M --data ... [--json]`: held-out error of a trained model.
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "train/evaluate.h"

namespace choreo::cli {

void register_eval(CLI::App& app) {
  struct Flags {
    EvalRequest req;
    bool json = false;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a model on held-out data");
  cmd->add_option("--model", f->req.model, "Model file")->required();
  cmd->add_option("--data", f->req.data, "Motion files or directories")->required();
  cmd->add_flag("--all", f->req.all_frames,
                "Score every frame, not only the validation split (for takes not trained on)");
  cmd->add_option("--device", f->req.device, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  cmd->add_option("--threads", f->req.threads, "CPU threads (default: the machine's idle cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--json", f->json, "Print one JSON object");
  add_read_flags(cmd, f->req.read);
  cmd->callback([f] {
    EvalResult r = evaluate_model(f->req);
    if (f->json) {
      fmt::print("{}\n", r.to_json().dump());
      return;
    }
    fmt::print("{}: {} model, {} frames in {} windows\n", f->req.model, to_string(r.family),
               r.frames, r.windows);
    if (r.nll) fmt::print("  NLL per frame:  {:.4f}\n", *r.nll);
    fmt::print("  MPJPE:          {:.5g} {}{}\n", r.mpjpe, r.unit == "unknown" ? "units" : r.unit,
               r.mpjpe_mm ? fmt::format(" ({:.2f} mm)", *r.mpjpe_mm) : "");
    if (r.encoder_mpjpe)
      fmt::print("  encoder alone:  {:.5g} {}{} (before the latents are refined)\n", *r.encoder_mpjpe,
                 r.unit == "unknown" ? "units" : r.unit,
                 r.encoder_mpjpe_mm ? fmt::format(" ({:.2f} mm)", *r.encoder_mpjpe_mm) : "");
  });
}

}  // namespace choreo::cli
