// `choreo render IN... OUT.html`: one self-contained HTML player of the takes, side by side
// (export/html_player.h). `choreo render IN... OUT.svg --strip`: a strip of stick figures, one
// row per take (export/strip_svg.h), to look at or put in a document.
#include <fmt/format.h>

#include <filesystem>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "export/html_player.h"
#include "export/strip_svg.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

void register_render(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render", "Write one self-contained HTML file (three.js inlined) that plays the takes side "
                "by side: orbit camera, play/pause, scrub slider; email it or put it on a page");
  struct Args {
    std::vector<std::string> files;
    std::string three;
    ReadOptions read;
    bool strip = false;
    std::vector<std::string> labels;
    StripOptions strip_options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("files", args->files, "Motion files to play, then the output .html")
      ->required()
      ->expected(2, -1);
  cmd->add_option("--three", args->three,
                  "three.js's build/three.module.js (default: $CHOREO_THREE_JS, else "
                  "web/node_modules/three in the source tree)");
  cmd->add_flag("--strip", args->strip,
                "Write an SVG strip of stick figures instead: one row per take, frames across");
  cmd->add_option("--labels", args->labels, "--strip: one label per take (default: file names)")
      ->delimiter(',');
  cmd->add_option("--columns", args->strip_options.columns, "--strip: frames per row")
      ->capture_default_str()
      ->check(CLI::Range(1, 200));
  cmd->add_option("--seconds", args->strip_options.seconds,
                  "--strip: draw only the first this many seconds of each take (0 = all)")
      ->check(CLI::NonNegativeNumber);
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    std::vector<std::string> inputs = args->files;
    const std::string output = inputs.back();
    inputs.pop_back();
    const std::string ext = std::filesystem::path(output).extension().string();
    if (args->strip) {
      if (ext != ".svg") throw_bad_argument(output + ": --strip writes .svg; got '" + ext + "'");
      if (!args->labels.empty() && args->labels.size() != inputs.size())
        throw_bad_argument(fmt::format("--labels has {} labels for {} takes", args->labels.size(),
                                       inputs.size()));
      std::vector<StripRow> rows;
      for (size_t i = 0; i < inputs.size(); ++i)
        rows.push_back({args->labels.empty() ? std::filesystem::path(inputs[i]).filename().string()
                                             : args->labels[i],
                        read_motion(inputs[i], args->read)});
      write_file_atomically(output, render_strip_svg(rows, args->strip_options));
      fmt::print("{}: {} row{} of {} figures\n", output, rows.size(), rows.size() == 1 ? "" : "s",
                 args->strip_options.columns);
      return;
    }
    if (ext != ".html" && ext != ".htm")
      throw_bad_argument(output + ": render writes .html (a GIF/MP4 needs a browser or an "
                                  "encoder choreo does not link); got '" + ext + "'");
    std::vector<Motion> takes;
    for (const auto& file : inputs) takes.push_back(read_motion(file, args->read));
    const ThreeSources three = load_three_js(find_three_js(args->three));
    write_file_atomically(output, render_html(takes, inputs, three));
    int frames = 0;
    for (const Motion& m : takes) frames = std::max(frames, m.frames);
    fmt::print("{}: {} take{}, {} frames at {} fps\n", output, takes.size(),
               takes.size() == 1 ? "" : "s", frames, takes[0].fps);
  });
}

}  // namespace choreo::cli
