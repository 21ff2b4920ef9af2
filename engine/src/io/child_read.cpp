#include "io/child_read.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "core/errors.hpp"

namespace arena {

ChildBytes::ChildBytes(int memory_file, std::size_t size) : size_(size) {
  if (size == 0) return;
  // MAP_POPULATE: one call maps every page, not one page fault each (costly in a VM).
  mapped_ = mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, memory_file, 0);
  if (mapped_ == MAP_FAILED) {
    mapped_ = nullptr;
    throw std::system_error(errno, std::generic_category(), "cannot map the data read by the child process");
  }
}

ChildBytes::ChildBytes(ChildBytes&& other) noexcept
    : owned_(std::move(other.owned_)), mapped_(other.mapped_), size_(other.size_) {
  other.mapped_ = nullptr;
  other.size_ = 0;
}

ChildBytes::~ChildBytes() {
  if (mapped_ != nullptr) munmap(mapped_, size_);
}

std::string_view ChildBytes::view() const {
  if (mapped_ != nullptr) return {static_cast<const char*>(mapped_), size_};
  return owned_;
}

namespace {

// The child's one reply on the pipe: a tag byte, a length (8 bytes), then for an error its message.
// The data goes to the memory file: a pipe would move a large IC in 64 KB turns of two processes,
// each a scheduling delay on a loaded machine.
constexpr char tag_done = 'd', tag_input_error = 'i', tag_other_error = 'o';
constexpr std::size_t header_size = 1 + sizeof(std::uint64_t);

bool write_all(int fd, const char* data, std::size_t size) {
  for (std::size_t sent = 0; sent < size;) {
    const ssize_t wrote = ::write(fd, data + sent, size - sent);
    if (wrote < 0 && errno == EINTR) continue;
    if (wrote <= 0) return false;
    sent += static_cast<std::size_t>(wrote);
  }
  return true;
}

void send(int fd, char tag, std::uint64_t length, const std::string& message = "") {
  char header[header_size];
  header[0] = tag;
  std::memcpy(header + 1, &length, sizeof length);
  if (write_all(fd, header, header_size)) write_all(fd, message.data(), message.size());
}

[[noreturn]] void run_child(int reply_fd, int data_fd, int log_fd, pid_t parent,
                            const std::function<void(const ByteSink&)>& read) {
  // A Ctrl-C reaches the whole process group: the parent records it, the child finishes its read.
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal_number, SIG_IGN);
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(0);  // the parent died before prctl
  // What the child prints (the reader's warnings; a crash report from glibc or a sanitizer) is
  // held for the parent, who passes it on only if the read came back (see pass_on_log).
  if (log_fd >= 0) dup2(log_fd, STDERR_FILENO);
  std::uint64_t written = 0;
  const ByteSink sink = [&](const void* data, std::size_t size) {
    if (!write_all(data_fd, static_cast<const char*>(data), size))
      throw std::system_error(errno, std::generic_category(), "cannot hand the read data to arena");
    written += size;
  };
  try {
    read(sink);
    send(reply_fd, tag_done, written);
  } catch (const InputError& e) {
    send(reply_fd, tag_input_error, std::strlen(e.what()), e.what());
  } catch (const std::exception& e) {
    send(reply_fd, tag_other_error, std::strlen(e.what()), e.what());
  } catch (...) {
    send(reply_fd, tag_other_error, 7, "unknown");
  }
  // _exit, not exit: no atexit handlers (HDF5's, the sanitizers'), no second flush of the
  // parent's buffered output.
  _exit(0);
}

// Everything the child writes to the pipe until it closes it (at its exit), or until `deadline`.
// Returns false on timeout.
bool read_reply(int fd, std::chrono::steady_clock::time_point deadline, std::string& reply) {
  for (;;) {
    const auto remaining =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (remaining <= 0) return false;
    pollfd ready{fd, POLLIN, 0};
    const int polled = poll(&ready, 1, static_cast<int>(std::min<long long>(remaining, 60'000)));
    if (polled < 0 && errno != EINTR) return true;  // cannot wait: let waitpid tell
    if (polled <= 0) continue;                      // a signal (recorded by its handler) or the 60 s tick
    char buffer[4096];
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return true;  // end of file: the child exited or died
    reply.append(buffer, static_cast<std::size_t>(got));
  }
}

ChildBytes read_here(const std::string& path, const std::string& why,
                     const std::function<void(const ByteSink&)>& read) {
  spdlog::warn("{}: {} ({}): reading it without a crash guard", path, why, std::strerror(errno));
  std::string bytes;
  read([&](const void* data, std::size_t size) { bytes.append(static_cast<const char*>(data), size); });
  return ChildBytes(std::move(bytes));
}

struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) close(fd);
  }
};

// The child's stderr, printed by the parent once the read came back. A read that crashed prints
// none of it: the report is one line naming the file (the crash is inside libhdf5, not arena).
void pass_on_log(int log_fd) {
  if (log_fd < 0 || lseek(log_fd, 0, SEEK_SET) != 0) return;
  char buffer[4096];
  for (ssize_t got; (got = ::read(log_fd, buffer, sizeof buffer)) > 0;)
    write_all(STDERR_FILENO, buffer, static_cast<std::size_t>(got));
}

}  // namespace

ChildBytes read_in_child(const std::string& path, const std::function<void(const ByteSink&)>& read,
                         std::chrono::seconds timeout) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return read_here(path, "cannot create a pipe", read);
  FileDescriptor reply_end{fds[0]}, child_end{fds[1]};
  const FileDescriptor data{memfd_create("arena-read", MFD_CLOEXEC)};
  if (data.fd < 0) return read_here(path, "cannot create a memory file", read);
  const FileDescriptor log{memfd_create("arena-read-log", MFD_CLOEXEC)};
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) return read_here(path, "cannot fork", read);
  if (child == 0) run_child(child_end.fd, data.fd, log.fd, parent, read);
  close(child_end.fd);
  child_end.fd = -1;  // the reply ends when the child's copy closes
  std::string reply;
  const bool finished = read_reply(reply_end.fd, std::chrono::steady_clock::now() + timeout, reply);
  if (!finished) kill(child, SIGKILL);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (!finished)
    throw InputError(path + ": the HDF5 library did not finish reading this file in " +
                     std::to_string(timeout.count()) + " s (corrupt structure?; ARENA_READ_TIMEOUT sets the limit)");
  if (WIFSIGNALED(status))
    throw InputError(path + ": the HDF5 library failed reading this file (corrupt structure; signal " +
                     std::to_string(WTERMSIG(status)) + ")");
  std::uint64_t length = 0;
  if (reply.size() >= header_size) std::memcpy(&length, reply.data() + 1, sizeof length);
  const std::string message = reply.size() >= header_size ? reply.substr(header_size) : "";
  const bool complete =
      reply.size() >= header_size && (reply[0] == tag_done ? message.empty() : message.size() == length);
  if (!complete)
    throw InputError(path + ": the HDF5 library failed reading this file (the reading process exited with status " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + " without a complete reply)");
  pass_on_log(log.fd);
  if (reply[0] == tag_input_error) throw InputError(message);
  if (reply[0] != tag_done) throw std::runtime_error(message);
  struct stat info {};
  if (fstat(data.fd, &info) != 0 || static_cast<std::uint64_t>(info.st_size) != length)
    throw std::runtime_error(path + ": the reading process handed over " + std::to_string(info.st_size) +
                             " bytes, not " + std::to_string(length));
  return ChildBytes(data.fd, length);
}

std::chrono::seconds hdf5_read_timeout(const std::string& path) {
  if (const char* text = std::getenv("ARENA_READ_TIMEOUT"); text != nullptr) {
    char* end = nullptr;
    errno = 0;
    const long seconds = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno != 0 || seconds < 1)
      throw InputError(std::string("ARENA_READ_TIMEOUT must be a whole number of seconds >= 1, got '") + text + "'");
    return std::chrono::seconds(seconds);
  }
  std::error_code error;
  const auto bytes = std::filesystem::file_size(path, error);
  return std::chrono::seconds(60 + (error ? 0 : static_cast<long long>(bytes / 1'000'000)));
}

}  // namespace arena
