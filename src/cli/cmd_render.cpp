// `choreo render IN... OUT.html`: one self-contained HTML player of the takes, side by side
// (export/html_player.h).
#include <fmt/format.h>

#include <filesystem>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "export/html_player.h"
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
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("files", args->files, "Motion files to play, then the output .html")
      ->required()
      ->expected(2, -1);
  cmd->add_option("--three", args->three,
                  "three.js's build/three.module.js (default: $CHOREO_THREE_JS, else "
                  "web/node_modules/three in the source tree)");
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    std::vector<std::string> inputs = args->files;
    const std::string output = inputs.back();
    inputs.pop_back();
    const std::string ext = std::filesystem::path(output).extension().string();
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
