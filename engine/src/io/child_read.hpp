#pragma once
// An HDF5 file read in a forked child process, so that a crash inside the library (Debian's
// libhdf5 1.10.8 dies with SIGSEGV, or corrupts its heap, on some corrupted files: see
// engine/fuzz/README.md) is reported as bad input instead of killing arena. The child does the
// whole read and hands its result back through a memory file: the parent never calls HDF5 on the
// file, so memory the library corrupted silently stays in the child too.
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace arena {

// What the child wrote, mapped read-only in the parent (or held in memory when nothing was forked).
class ChildBytes {
 public:
  ChildBytes() = default;
  explicit ChildBytes(std::string bytes) : owned_(std::move(bytes)) {}
  ChildBytes(int memory_file, std::size_t size);  // maps the file
  ChildBytes(ChildBytes&& other) noexcept;
  ChildBytes(const ChildBytes&) = delete;
  ChildBytes& operator=(const ChildBytes&) = delete;
  ChildBytes& operator=(ChildBytes&&) = delete;
  ~ChildBytes();
  std::string_view view() const;

 private:
  std::string owned_;
  void* mapped_ = nullptr;
  std::size_t size_ = 0;
};

// `write(data, size)` appends to what the parent receives.
using ByteSink = std::function<void(const void* data, std::size_t size)>;

// Runs `read` in a forked child and returns the bytes it wrote to its sink. Otherwise throws:
// - InputError with the child's message if `read` threw InputError; std::runtime_error with the
//   message for any other exception;
// - InputError "PATH: the HDF5 library failed reading this file (corrupt structure; signal N)" if
//   the child died by a signal;
// - InputError naming PATH if the child did not finish within `timeout` (it is killed).
// If pipe, memory file or fork fails, `read` runs in this process instead (a warning says it is
// unguarded). SIGINT, SIGTERM and SIGHUP are ignored in the child (the parent's handler records
// them and the run stops as usual after the read); the child is killed if the parent dies.
// The child's stderr is printed by the parent if the read came back (warnings, errors) and dropped
// if the child crashed or hung, so that the report stays one line.
ChildBytes read_in_child(const std::string& path, const std::function<void(const ByteSink&)>& read,
                         std::chrono::seconds timeout);

// How long reading `path` may take before it counts as hung: 60 s plus 1 s per MB of file (a slow
// network file system reads faster than that). ARENA_READ_TIMEOUT (whole seconds) overrides it.
std::chrono::seconds hdf5_read_timeout(const std::string& path);

}  // namespace arena
