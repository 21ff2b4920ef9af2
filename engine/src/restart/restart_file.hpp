#pragma once
// Restart files (issue 8): the whole state of a run as one checksummed binary blob, written to a
// temporary name and renamed, with the previous file kept, so that a kill at any moment leaves at
// least one complete file. They are only valid for the same binary (raw particle structs).
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace arena {

// What `arena run --restart DIR` needs before it can construct anything.
struct RestartHeader {
  std::string parameter_file;          // absolute path of the original parameter file
  std::vector<std::string> overrides;  // its --set overrides
  std::string scheme, kernel, git_commit;
  double time = 0;
  std::uint64_t steps = 0;
};

class RestartWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* bytes = reinterpret_cast<const char*>(&value);
    buffer_.append(bytes, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(values.size());
    buffer_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void put_string(const std::string& text) {
    put<std::uint64_t>(text.size());
    buffer_.append(text);
  }
  void put_header(const RestartHeader& header);
  const std::string& bytes() const { return buffer_; }

 private:
  std::string buffer_;
};

class RestartReader {
 public:
  RestartReader(std::string bytes, std::string origin) : buffer_(std::move(bytes)), origin_(std::move(origin)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    std::vector<T> values(n);
    if (n) std::memcpy(values.data(), take(n * sizeof(T)), n * sizeof(T));
    return values;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    return std::string(take(n), n);
  }
  RestartHeader get_header();
  const std::string& origin() const { return origin_; }

 private:
  const char* take(std::size_t n);
  std::string buffer_;
  std::string origin_;
  std::size_t offset_ = 0;
};

// DIR/restart.bin (DIR/restart.prev.bin keeps the one before). Throws std::runtime_error on I/O.
void write_restart(const std::string& dir, const RestartWriter& writer);
// The newest complete and intact file of DIR; throws InputError naming DIR if there is none.
RestartReader read_restart(const std::string& dir);
// The files of a finished run (restart.bin, restart.prev.bin, a partial restart.bin.tmp), and DIR
// if that leaves it empty; a file that cannot be removed is left.
void remove_restarts(const std::string& dir);

}  // namespace arena
