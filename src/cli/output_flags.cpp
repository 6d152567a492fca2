// --clean-feet for the commands that write generated takes: the flag, the early check, the call.
#include "cli/output_flags.h"

#include <fmt/format.h>

#include <algorithm>

#include "edit/clean_feet.h"

namespace choreo::cli {

void add_clean_feet_flag(CLI::App* cmd, bool& clean_feet) {
  cmd->add_flag("--clean-feet", clean_feet,
                "Keep planted feet planted: each foot contact (found from the feet's height and "
                "speed) is locked in place by two-bone IK on the leg, blended in and out; needs a "
                "skeleton with legs (see docs/generation.md)");
}

void require_feet(const Motion& like, const std::string& what) { legs_of(like, what); }

void clean_takes_feet(std::vector<Motion>& takes, std::vector<GeneratedTakeRecord>& records,
                      const std::string& what, const std::vector<std::pair<int, int>>& spans) {
  CleanFeetOptions options;
  for (const auto& [begin, end] : spans) options.spans.push_back({begin, end});
  int contacts = 0;
  double before = 0, after = 0, worst_edge = 0;
  int skated = 0;
  for (size_t k = 0; k < takes.size(); ++k) {
    const CleanFeetReport r = clean_feet(takes[k], options, fmt::format("{} (take {})", what, k));
    contacts += r.contacts;
    if (r.skating_before && r.skating_after) before += *r.skating_before, after += *r.skating_after, ++skated;
    const double edge = r.acceleration_p95 > 0 ? r.edge_acceleration_added / r.acceleration_p95 : 0.0;
    worst_edge = std::max(worst_edge, edge);
    auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    if (k < records.size())
      records[k].extra["clean_feet"] = {{"contacts", r.contacts},
                                        {"frames_changed", r.frames_changed},
                                        {"foot_skating_before", opt(r.skating_before)},
                                        {"foot_skating_after", opt(r.skating_after)},
                                        {"edge_acceleration", r.edge_acceleration},
                                        {"edge_acceleration_before", r.edge_acceleration_before},
                                        {"edge_acceleration_added", r.edge_acceleration_added},
                                        {"acceleration_p95", r.acceleration_p95}};
  }
  const std::string skating =
      skated ? fmt::format("; foot skating {:.3g} -> {:.3g} {}/s (mean over takes)", before / skated, after / skated,
                           takes.front().unit == Unit::Unknown ? "units" : to_string(takes.front().unit))
             : "";
  fmt::print("clean feet: {} contact(s) locked in {} take(s){}; acceleration at a contact's edge raised by "
             "at most {:.2f}x the take's 95th percentile\n",
             contacts, takes.size(), skating, worst_edge);
}

}  // namespace choreo::cli
