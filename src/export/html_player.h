// `choreo render`: one self-contained HTML file that plays takes side by side (stick figures,
// floor grid, orbit camera, play/pause, a scrub slider and a frame counter), with three.js and
// the motion data inlined so that it can be emailed or put on a web page as is. Where the
// browser has no WebGL it draws the same figures on a 2D canvas.
//
//   ThreeSources three = load_three_js(find_three_js(""));
//   std::string html = render_html({take_a, take_b}, {"a.bvh", "b.npy"}, three);
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct ThreeSources {
  std::string module_js;  // three.module.js (an ES module)
  std::string core_js;    // three.core.js when the module imports it (three >= r170), else ""
};

// Where three.module.js is: `explicit_path` if not empty, else $CHOREO_THREE_JS, else the
// compile-time CHOREO_THREE_JS, else web/node_modules/three/build/three.module.js (or .min.js)
// under the current directory or a parent of the running executable's directory. Throws (Io)
// listing the places tried and how to install it when none exists.
std::string find_three_js(const std::string& explicit_path);
// Reads the module and, when it imports './three.core.js', that file beside it.
ThreeSources load_three_js(const std::string& module_path);

// Every take is turned Y-up and scaled to metres (takes of unknown unit to a 1.7 m figure),
// set on the floor and placed side by side along X. Lines follow each take's edges (or its
// skeleton's bones); invalid samples are not drawn.
std::string render_html(const std::vector<Motion>& takes, const std::vector<std::string>& titles,
                        const ThreeSources& three);

}  // namespace choreo
