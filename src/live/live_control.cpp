#include "live/live_control.h"

#include <fmt/format.h>

#include "motion/error.h"

namespace choreo {

namespace {

bool number_arg(const OscMessage& m, float& out) {
  if (m.args.size() != 1) return false;
  if (const auto* f = std::get_if<float>(&m.args[0])) return out = *f, true;
  if (const auto* i = std::get_if<int32_t>(&m.args[0])) return out = float(*i), true;
  return false;
}

bool string_arg(const OscMessage& m, std::string& out) {
  if (m.args.size() != 1 || !std::holds_alternative<std::string>(m.args[0])) return false;
  out = std::get<std::string>(m.args[0]);
  return !out.empty();
}

}  // namespace

bool apply_control(LiveStream& stream, const OscMessage& m) {
  auto ignore = [&](const std::string& expected) {
    stream.report_error(fmt::format("control {} ({}): expected {}, ignored", printable(m.address),
                                    m.types().empty() ? "no arguments" : "types " + m.types(),
                                    expected),
                        /*ignored_control=*/true);
    return false;
  };
  float value = 0;
  std::string text;
  if (m.address == "/choreo/sigma")
    return number_arg(m, value) ? (stream.set_sigma(value), true) : ignore("one number");
  if (m.address == "/choreo/temperature")
    return number_arg(m, value) ? (stream.set_temperature(value), true) : ignore("one number");
  if (m.address == "/choreo/seed") {
    if (m.args.size() == 1 && std::holds_alternative<int32_t>(m.args[0]) &&
        std::get<int32_t>(m.args[0]) >= 0)
      return stream.set_seed(uint64_t(std::get<int32_t>(m.args[0]))), true;
    return ignore("one int >= 0");
  }
  if (m.address == "/choreo/joints")
    return m.args.size() == 1 && std::holds_alternative<std::string>(m.args[0])
               ? (stream.set_joints(std::get<std::string>(m.args[0])), true)
               : ignore("one string (a body region: arms, legs, left-arm ..., or all)");
  if (m.address == "/choreo/model")
    return string_arg(m, text) ? (stream.set_model(text), true) : ignore("one string (a model file)");
  if (m.address == "/choreo/prompt")
    return string_arg(m, text) ? (stream.set_prompt(text), true) : ignore("one string (a take)");
  if (m.address == "/choreo/respond") {
    if (m.args.size() == 1 && number_arg(m, value) && value == 0) return true;  // a button's release
    if (m.args.size() > 1) return ignore("no arguments");
    stream.respond();
    return true;
  }
  if (m.address == "/choreo/pause" || m.address == "/choreo/resume") {
    // TouchOSC buttons send 1 on press and 0 on release: only the press counts.
    if (m.args.size() == 1 && number_arg(m, value) && value == 0) return true;
    if (m.args.size() > 1) return ignore("no arguments");
    stream.set_paused(m.address == "/choreo/pause");
    return true;
  }
  return ignore(
      "one of /choreo/sigma f, /choreo/temperature f, /choreo/seed i, /choreo/joints s, "
      "/choreo/model s, /choreo/prompt s, /choreo/respond, /choreo/pause, /choreo/resume");
}

LiveControlServer::LiveControlServer(const OscEndpoint& at, const std::string& flag,
                                     LiveStream& stream)
    : receiver_(
          at, flag,
          [&stream](const std::vector<OscMessage>& packet) {
            for (const auto& m : packet) apply_control(stream, m);
          },
          [&stream](const std::string& error) {
            stream.report_error("control: " + error + ", ignored", /*ignored_control=*/true);
          }) {}

}  // namespace choreo
