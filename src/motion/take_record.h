// What made a generated take, in one record with one vocabulary: the takes.json index that
// generate, vary, sample, fill and duet write beside a directory of takes (read back by
// read_motion for the shape and by `choreo eval-motion` for the source), and the settings the
// studio stores with a take it made. Torch-free, so that motion/io.h reads the index too.
//
//   takes.json: {"shape": {"format": "choreo-motion", "names": [..], "skeleton": {..}, ...},
//                "takes": [{"file": "take_000.npy", "frames": 600, "fps": 30, "kind": "vary",
//                           "model": "/abs/phrases.choreo", "seed": 0, "sigma": 1, ...}]}
//
//   GeneratedTakeRecord r;
//   r.kind = TakeKind::Vary; r.model = path; r.seed = 3; r.sigma = 1.5f;
//   r.extra["joints"] = "arms";      // what only this kind records
//   nlohmann::json j = r.to_json();  // {"kind": "vary", "joints": "arms", "model": ..., ...}
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "motion/motion.h"

namespace choreo {

// What made the take, spelled as the studio's workspace has always stored it. Files written by
// choreo before this vocabulary say "rnn", "vae-vary" and "vae-sample"; they still load.
enum class TakeKind {
  Continue,    // "continue": an RNN's dance, continuing a prompt or from the training data
  Vary,        // "vary": σ-variations of a real phrase (sequence VAE)
  Sample,      // "sample": unprompted phrases (sequence VAE)
  Fill,        // "fill": gaps of a take made anew
  LatentPath,  // "latent-path": a path drawn on the pose-AE's latent map
  Perturb,     // "perturb": a take's latent path shaken
  Piece,       // "piece": a studio piece rendered as one take
  Partner,     // "duet-partner": a duet partner made for a given dancer
  Duet,        // "duet": two dancers joined into one duet take
};

std::string_view to_string(TakeKind kind);
// Throws choreo::Error (BadArgument): "kind 'x': expected continue, vary, sample, ...".
TakeKind parse_take_kind(std::string_view word);

struct GeneratedTakeRecord {
  // What choreo writes always says; an index written by hand (only "file" and "fps", for the
  // shape) need not.
  std::optional<TakeKind> kind;
  std::string model;  // the model file (absolute on the CLI), or empty: none made it
  std::optional<uint64_t> seed;
  std::optional<float> sigma;        // a VAE's σ (generate/sampling_controls.h)
  std::optional<float> temperature;  // an RNN's component pick
  std::string source;                // the take varied or filled, or empty
  std::optional<int> start;          // its first frame the take stands on
  std::optional<int> frames;         // the take's
  std::optional<float> fps;          // the take's
  std::string file;                  // the take's file name beside takes.json, or empty
  // What one kind alone records ("gaps", "joints", "mode", "prompt", "clean_feet", ...), kept
  // as written. An object; a key of a field above is the field's, never extra's.
  nlohmann::json extra = nlohmann::json::object();

  nlohmann::json to_json() const;
  // Throws choreo::Error (BadInput naming `where`) for a field of the wrong type or an unknown
  // kind; the old kinds map to theirs.
  static GeneratedTakeRecord from_json(const nlohmann::json& j, const std::string& where);
};

// takes.json: the shape the NPY and CSV takes beside it lack, and one record per take.
struct TakeIndex {
  std::optional<Motion>
      shape;  // names, skeleton, edges, up, unit; 0 frames. None before choreo kept it
  std::vector<GeneratedTakeRecord> takes;

  // The record whose file is `file` (a name, not a path), or null.
  const GeneratedTakeRecord* find(const std::string& file) const;
};

std::string encode_take_index(const TakeIndex& index);
// Throws choreo::Error (BadInput naming `path`) for text that is not JSON or a record
// from_json refuses.
TakeIndex parse_take_index(const std::string& text, const std::string& path);

// DIR/takes.json for the take at DIR/FILE ("./takes.json" for a bare name).
std::string take_index_path(const std::string& take_path);

}  // namespace choreo
