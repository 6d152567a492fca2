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

void append_line(const std::string& path, std::string_view line) {
  std::string bytes(line);
  bytes += '\n';
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw_io(path, std::string("cannot open for appending: ") + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw_io(path, std::string("append failed: ") + std::strerror(err));
    }
    done += size_t(n);
  }
  ::close(fd);
}

bool is_atomic_write_temporary(const std::string& file_name) {
  // ".NAME.tmpDIGITS", as temporary_name_for() makes them.
  if (file_name.size() < 6 || file_name[0] != '.') return false;
  const size_t tmp = file_name.rfind(".tmp");
  if (tmp == std::string::npos || tmp == 0 || tmp + 4 >= file_name.size()) return false;
  for (size_t i = tmp + 4; i < file_name.size(); ++i)
    if (file_name[i] < '0' || file_name[i] > '9') return false;
  return true;
}

int remove_stale_temporaries(const std::string& path) {
  fs::path target(path);
  const std::string prefix = "." + target.filename().string() + ".tmp";
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && is_atomic_write_temporary(name)) {
      std::error_code rm;
      if (fs::remove(entry.path(), rm)) ++removed;
    }
  }
  return removed;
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
