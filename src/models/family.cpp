#include "models/family.h"

#include <fmt/format.h>

#include <array>
#include <stdexcept>

#include "motion/error.h"

namespace choreo {

std::span<const FamilyInfo> families() { return kFamilies; }

const FamilyInfo& family_info(Family family) {
  for (const FamilyInfo& f : kFamilies)
    if (f.family == family) return f;
  throw std::logic_error(fmt::format("no descriptor for family {}", int(family)));
}

const FamilyInfo* find_family(const std::string& name) {
  for (const FamilyInfo& f : kFamilies)
    if (name == f.name) return &f;
  return nullptr;
}

const char* to_string(Family family) { return family_info(family).name; }

Family parse_family(const std::string& text) {
  if (const FamilyInfo* f = find_family(text)) return f->family;
  throw_bad_argument(fmt::format("unknown model family '{}': expected {}", text, family_names()));
}

std::string family_names(const char* last_joiner) {
  std::string out;
  for (size_t i = 0; i < std::size(kFamilies); ++i) {
    if (i > 0) out += i + 1 == std::size(kFamilies) ? fmt::format(" {} ", last_joiner) : ", ";
    out += kFamilies[i].name;
  }
  return out;
}

}  // namespace choreo
