// The switches of the settings table (models/options.cpp): boolean settings that `choreo train`
// spells as flags of their own (--no-rotate sets "rotate" to false). Kept out of options.h,
// which most of the tree includes, because only the CLI and its tests read them.
#pragma once

#include <string>
#include <vector>

namespace choreo {

struct SettingSwitch {
  std::string flag;   // without "--": "no-rotate"
  std::string key;    // the setting it sets, as in a --config file: "rotate"
  bool value = true;  // what it sets the key to
  std::string help;   // one line, for --help
};
// In table order, a key's "on" flag before its "off" flag; where a command line gives both, the
// later one here wins (--keep-orientation over --remove-orientation).
const std::vector<SettingSwitch>& setting_switches();

}  // namespace choreo
