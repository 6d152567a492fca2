// Flags that control how input files are read, shared by every subcommand that reads takes.
#pragma once

#include <CLI/CLI.hpp>

#include "motion/io.h"

namespace choreo::cli {

inline void add_read_flags(CLI::App* cmd, ReadOptions& read) {
  cmd->add_option("--layout", read.npy_layout,
                  "NPY axis order: auto, frames-points-xyz or points-frames-xyz")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "frames-points-xyz", "points-frames-xyz"}));
  cmd->add_option("--channels", read.channels,
                  "NPY/CSV: leading channels per point that are xyz (extra ones are ignored)")
      ->capture_default_str()
      ->check(CLI::Range(3, 64));
  cmd->add_option("--input-fps", read.fps,
                  "Frame rate of inputs that carry none (NPY, CSV, bare JSON); 0 = the format's "
                  "default (30, or 35 for the paper's JSON)")
      ->capture_default_str()
      ->check(CLI::Range(0.0f, 10000.0f));
  cmd->add_flag("--end-sites", read.bvh_end_sites, "BVH: also read End Site positions as points");
  cmd->add_flag("--model-outputs", read.c3d_model_outputs,
                "C3D: also read model outputs stored as points (POINT:ANGLES, FORCES, MOMENTS, "
                "POWERS ...); by default only markers are read");
}

}  // namespace choreo::cli
