// Writes that never leave a partial file behind: everything goes to a temporary file in the
// same directory, is flushed to disk, then renamed over the destination in one step.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace choreo {

// Calls `write(stream)`; on success renames the temporary file to `path`. If `write` throws,
// the temporary file is removed and the exception propagates; `path` is untouched.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_file_atomically(const std::string& path, std::string_view bytes);

// Reads a whole file; throws choreo::Error (Io) naming the file when it cannot.
std::string read_file(const std::string& path);

}  // namespace choreo
