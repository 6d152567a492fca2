// `choreo duet join LEAD FOLLOW OUT [--fps F]` and `choreo duet split DUET LEAD_OUT FOLLOW_OUT`:
// two dancers into one duet take and back (duet/duet_take.h). Any format that names points holds
// a duet; a BVH or GLB output holds one dancer, so split writes those through the character
// export (export/character_export.h) like `choreo export` does.
#include <fmt/format.h>

#include <filesystem>

#include "cli/commands.h"
#include "cli/output_flags.h"
#include "cli/read_flags.h"
#include "duet/duet_take.h"
#include "export/character_export.h"
#include "generate/take_output.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/resample.h"

namespace choreo::cli {
namespace {

// A solo take to `path`: BVH and GLB fitted on its skeleton, other formats written as they are.
// Encoded before anything is written, so a take that cannot be fitted leaves no file.
std::string encode_dancer(const Motion& take, const std::string& path, const std::string& what) {
  return encode_take(take, format_from_path(path, FormatUse::Write), what);
}

}  // namespace

void register_duet(CLI::App& app) {
  auto* cmd = app.add_subcommand("duet", "Two dancers in one take: join a lead and a follower, or split a duet");
  cmd->require_subcommand(1);

  struct JoinArgs {
    std::string lead, follow, out, format = "json";
    float fps = 0.0f;
    ReadOptions read;
  };
  auto j = std::make_shared<JoinArgs>();
  // BVH and GLB hold one figure: a duet is written in the formats that hold points as they are.
  const FormatUse duet_formats = FormatUse::WritePositions;
  auto* join = cmd->add_subcommand(
      "join",
      "LEAD FOLLOW OUT: one take holding both dancers (points lead:NAME, follow:NAME); OUT "
      "is a " +
          format_extensions(duet_formats, " ", " ") +
          " file, or a directory "
          "(DIR/take_000.EXT and a takes.json that keeps the names beside NPY and CSV)");
  join->add_option("lead", j->lead, "The lead's take")->required();
  join->add_option("follow", j->follow, "The follower's take, frame-synchronised with the lead's")->required();
  join->add_option("out", j->out, "The duet take to write: a file, or a directory")->required();
  join->add_option("--format", j->format, "File format inside an OUT directory")
      ->capture_default_str()
      ->check(format_check(duet_formats));
  join->add_option("--fps", j->fps, "Resample both dancers to this frame rate first")->check(CLI::Range(0.001f, 10000.0f));
  add_read_flags(join, j->read);
  join->callback([j, duet_formats] {
    if (is_character_path(j->out))
      throw_bad_argument(fmt::format(
          "{}: a {} file holds one figure; write the duet as {} (choreo export "
          "writes one file per dancer)",
          j->out, format_extensions(FormatUse::WriteFitted), format_extensions(duet_formats)));
    Motion lead = read_motion(j->lead, j->read), follow = read_motion(j->follow, j->read);
    if (j->fps > 0) {
      if (lead.fps != j->fps) lead = resample(lead, j->fps);
      if (follow.fps != j->fps) follow = resample(follow, j->fps);
    }
    const Motion duet = join_duet(lead, follow, j->lead, j->follow);
    GeneratedTakeRecord record;
    record.kind = TakeKind::Duet;
    record.extra = {{"lead", std::filesystem::absolute(j->lead).string()},
                    {"follow", std::filesystem::absolute(j->follow).string()}};
    const auto paths = write_takes(j->out, j->format, {duet}, {record});
    fmt::print("{}: a duet of {} frames at {:g} fps, lead {} points, follower {} points\n", paths.front(),
               duet.frames, duet.fps, lead.points, follow.points);
  });

  struct SplitArgs {
    std::string duet, lead_out, follow_out;
    ReadOptions read;
  };
  auto s = std::make_shared<SplitArgs>();
  auto* split = cmd->add_subcommand("split", "DUET LEAD_OUT FOLLOW_OUT: the two dancers of a duet take, each as its own take");
  split->add_option("duet", s->duet, "A duet take (choreo duet join)")->required();
  split
      ->add_option(
          "lead_out", s->lead_out,
          "The lead's take to write (" + format_extensions(FormatUse::Write, " ", " ") + ")")
      ->required();
  split->add_option("follow_out", s->follow_out, "The follower's take to write")->required();
  add_read_flags(split, s->read);
  split->callback([s] {
    for (const std::string& out : {s->lead_out, s->follow_out})
      format_from_path(out, FormatUse::Write);
    if (s->lead_out == s->follow_out)
      throw_bad_argument("LEAD_OUT and FOLLOW_OUT are the same file");
    const DuetPair pair = split_duet(read_motion(s->duet, s->read), s->duet);
    const std::string lead = encode_dancer(pair.lead, s->lead_out, s->duet + " (lead)");
    const std::string follow = encode_dancer(pair.follow, s->follow_out, s->duet + " (follower)");
    write_file_atomically(s->lead_out, lead);
    write_file_atomically(s->follow_out, follow);
    fmt::print("{}: lead, {} points; {}: follower, {} points; {} frames at {:g} fps\n", s->lead_out,
               pair.lead.points, s->follow_out, pair.follow.points, pair.lead.frames, pair.lead.fps);
  });
}

}  // namespace choreo::cli
