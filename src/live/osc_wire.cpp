#include "live/osc_wire.h"

#include <fmt/format.h>
#include <lo/lo.h>

#include <cstring>
#include <limits>
#include <memory>

namespace choreo {

namespace {

struct MessageFree {
  void operator()(lo_message m) const { lo_message_free(m); }
};
using MessagePtr = std::unique_ptr<std::remove_pointer_t<lo_message>, MessageFree>;

struct BundleFree {
  void operator()(lo_bundle b) const { lo_bundle_free_recursive(b); }
};
using BundlePtr = std::unique_ptr<std::remove_pointer_t<lo_bundle>, BundleFree>;

lo_message to_lo(const OscMessage& m) {
  lo_message out = lo_message_new();
  for (const auto& a : m.args) {
    if (const auto* i = std::get_if<int32_t>(&a)) lo_message_add_int32(out, *i);
    else if (const auto* f = std::get_if<float>(&a)) lo_message_add_float(out, *f);
    else lo_message_add_string(out, std::get<std::string>(a).c_str());
  }
  return out;
}

uint32_t read_be32(const uint8_t* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

bool decode_message(const uint8_t* data, size_t size, std::vector<OscMessage>& out,
                    std::string& error) {
  // liblo reads (and byte-swaps) in place: give it a copy.
  std::vector<uint8_t> copy(data, data + size);
  int result = 0;
  MessagePtr m(lo_message_deserialise(copy.data(), copy.size(), &result));
  if (!m) {
    error = fmt::format("malformed OSC message of {} bytes (liblo error {})", size, result);
    return false;
  }
  // The path is the message's first, NUL-terminated field (checked by the deserialiser).
  OscMessage msg;
  msg.address = reinterpret_cast<const char*>(data);
  const char* types = lo_message_get_types(m.get());
  lo_arg** argv = lo_message_get_argv(m.get());
  for (int k = 0; types && types[k]; ++k) {
    const lo_arg& a = *argv[k];
    switch (types[k]) {
      case LO_INT32: msg.args.emplace_back(a.i); break;
      case LO_FLOAT: msg.args.emplace_back(a.f); break;
      case LO_STRING: case LO_SYMBOL: msg.args.emplace_back(std::string(&a.s)); break;
      case LO_DOUBLE: msg.args.emplace_back(float(a.d)); break;
      case LO_INT64:
        if (a.h < std::numeric_limits<int32_t>::min() || a.h > std::numeric_limits<int32_t>::max()) {
          error = fmt::format("{}: int64 argument {} does not fit an int32", msg.address, k + 1);
          return false;
        }
        msg.args.emplace_back(int32_t(a.h));
        break;
      case LO_TRUE: msg.args.emplace_back(int32_t(1)); break;
      case LO_FALSE: msg.args.emplace_back(int32_t(0)); break;
      default:
        error = fmt::format("{}: argument {} has type '{}', expected one of i f s d h T F",
                            msg.address, k + 1, types[k]);
        return false;
    }
  }
  out.push_back(std::move(msg));
  return true;
}

constexpr char kBundleTag[] = "#bundle";  // with its NUL: 8 bytes, then an 8-byte timetag

bool decode(const uint8_t* data, size_t size, std::vector<OscMessage>& out, std::string& error,
            int depth) {
  if (size >= 16 && std::memcmp(data, kBundleTag, 8) == 0) {
    if (depth > 8) {
      error = "OSC bundles nested more than 8 deep";
      return false;
    }
    size_t at = 16;
    while (at < size) {
      if (size - at < 4) {
        error = fmt::format("OSC bundle: byte {}: element size cut short", at);
        return false;
      }
      const uint32_t n = read_be32(data + at);
      at += 4;
      if (n > size - at || n % 4 != 0) {
        error = fmt::format("OSC bundle: byte {}: element of {} bytes in {} remaining", at - 4, n,
                            size - at);
        return false;
      }
      if (!decode(data + at, n, out, error, depth + 1)) return false;
      at += n;
    }
    return true;
  }
  if (size == 0 || data[0] != '/') {
    error = fmt::format("not an OSC packet ({} bytes, expected '/' or '#bundle' first)", size);
    return false;
  }
  return decode_message(data, size, out, error);
}

}  // namespace

std::vector<uint8_t> encode_bundle(const std::vector<OscMessage>& messages) {
  BundlePtr bundle(lo_bundle_new(LO_TT_IMMEDIATE));
  // The bundle keeps pointers to the paths: they must outlive the serialisation.
  for (const auto& m : messages) lo_bundle_add_message(bundle.get(), m.address.c_str(), to_lo(m));
  size_t size = lo_bundle_length(bundle.get());
  std::vector<uint8_t> bytes(size);
  lo_bundle_serialise(bundle.get(), bytes.data(), &size);
  bytes.resize(size);
  return bytes;
}

std::vector<uint8_t> encode_message(const OscMessage& message) {
  MessagePtr m(to_lo(message));
  size_t size = lo_message_length(m.get(), message.address.c_str());
  std::vector<uint8_t> bytes(size);
  lo_message_serialise(m.get(), message.address.c_str(), bytes.data(), &size);
  bytes.resize(size);
  return bytes;
}

bool decode_packet(const uint8_t* data, size_t size, std::vector<OscMessage>& out,
                   std::string& error) {
  return decode(data, size, out, error, 0);
}

}  // namespace choreo
