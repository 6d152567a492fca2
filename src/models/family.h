// The model families: what the CLI, the studio and the model file call each one, and how it is
// described to a user. Torch-free. Its training half (how it is batched, trained, validated and
// evaluated) is its file in src/train/families/. docs/architecture.md, "Adding a
// family", lists every file a new family touches.
//
//   for (const FamilyInfo& f : families()) fmt::print("{}: {}\n", f.name, f.summary);
//   Family fam = parse_family("seq-vae");
#pragma once

#include <span>
#include <string>

namespace choreo {

enum class Family { Rnn, PoseAe, SeqVae };

struct FamilyInfo {
  Family family;
  const char* name;     // "rnn": `choreo train rnn`, the file's "family", the studio's JSON
  const char* title;    // "LSTM + MDN": the studio's family menu
  const char* summary;  // one line: the studio's menu, docs
};

// The families, in the order the CLI lists them: a new family is one row here (and its
// training half one line in train/families/families.cpp, which torch-free programs such as the
// fuzzers do not link).
inline constexpr FamilyInfo kFamilies[] = {
    {Family::Rnn, "rnn", "LSTM + MDN",
     "continues a phrase or dances unprompted, frame by frame (the paper's LSTM + MDN)"},
    {Family::PoseAe, "pose-ae", "pose autoencoder",
     "a map of the dancer's poses: latent walks, drawn paths, seams"},
    {Family::SeqVae, "seq-vae", "sequence VAE",
     "whole phrases: σ-variations of a phrase, unprompted samples, fills"},
};

// Every family, in the order the CLI lists them.
std::span<const FamilyInfo> families();
const FamilyInfo& family_info(Family family);
// Null for a name no family has.
const FamilyInfo* find_family(const std::string& name);

const char* to_string(Family family);          // family_info(family).name
Family parse_family(const std::string& text);  // throws choreo::Error (BadArgument) listing the names
// "rnn, pose-ae or seq-vae": for messages and help.
std::string family_names(const char* last_joiner = "or");

}  // namespace choreo
