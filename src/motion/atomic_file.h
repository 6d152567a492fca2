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

// Appends `line` and a newline to a log file in one write(2) on an O_APPEND descriptor, so a
// process killed at any moment leaves whole lines (at worst a final line without its newline,
// which readers of such logs ignore). Creates the file when missing.
void append_line(const std::string& path, std::string_view line);

// Removes the temporary files that write_file_atomically(path) leaves when its process is
// killed mid-write (".NAME.tmpNNN" beside path). Call it only while nothing else writes `path`.
// Returns how many were removed.
int remove_stale_temporaries(const std::string& path);
// Whether `file_name` (no folder) is such a temporary file.
bool is_atomic_write_temporary(const std::string& file_name);

// Reads a whole file; throws choreo::Error (Io) naming the file when it cannot.
std::string read_file(const std::string& path);

}  // namespace choreo
