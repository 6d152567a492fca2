#include "motion/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "motion/error.h"

namespace choreo {
namespace fs = std::filesystem;

namespace {

std::string temporary_name_for(const std::string& path) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  fs::path p(path);
  std::string name = "." + p.filename().string() + ".tmp" + std::to_string(rng() % 1000000000);
  return (p.parent_path() / name).string();
}

void fsync_path(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  fs::path target(path);
  if (target.has_parent_path() && !fs::exists(target.parent_path()))
    throw_io(path, "the directory " + target.parent_path().string() + " does not exist");
  const std::string tmp = temporary_name_for(path);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw_io(path, std::string("cannot create a temporary file: ") + std::strerror(errno));
      write(out);
      out.flush();
      if (!out) throw_io(path, "write failed (disk full?)");
    }
    fsync_path(tmp);
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw_io(path, "cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  write_file_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), bytes.size()); });
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw_io(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_io(path, std::string("cannot open: ") + std::strerror(errno));
  std::string data;
  in.seekg(0, std::ios::end);
  auto size = in.tellg();
  if (size < 0) throw_io(path, "cannot determine the file size");
  data.resize(size_t(size));
  in.seekg(0);
  in.read(data.data(), size);
  if (!in) throw_io(path, "read failed");
  return data;
}

}  // namespace choreo
