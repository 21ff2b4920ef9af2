#include "restart/restart_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/errors.hpp"

namespace arena {
namespace {

constexpr char magic[8] = {'A', 'R', 'E', 'N', 'A', 'R', 'S', 'T'};
constexpr std::uint32_t format_version = 3;  // 2: RunSummary gained list_builds; 3: the Stepper its drift ticks

// FNV-1a: enough to tell a torn or truncated file from a complete one.
std::uint64_t checksum(const char* data, std::size_t n) {
  std::uint64_t hash = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) hash = (hash ^ static_cast<unsigned char>(data[i])) * 1099511628211ULL;
  return hash;
}

// Empty string when `path` is missing, truncated or corrupt.
std::string intact_payload(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::stringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  constexpr std::size_t head = sizeof magic + sizeof format_version + 2 * sizeof(std::uint64_t);
  if (bytes.size() < head || bytes.compare(0, sizeof magic, magic, sizeof magic) != 0) return {};
  std::uint32_t version;
  std::uint64_t size, sum;
  std::memcpy(&version, bytes.data() + sizeof magic, sizeof version);
  std::memcpy(&size, bytes.data() + sizeof magic + sizeof version, sizeof size);
  std::memcpy(&sum, bytes.data() + sizeof magic + sizeof version + sizeof size, sizeof sum);
  if (version != format_version || bytes.size() != head + size) return {};
  if (checksum(bytes.data() + head, size) != sum) return {};
  return bytes.substr(head);
}

}  // namespace

void RestartWriter::put_header(const RestartHeader& h) {
  put_string(h.parameter_file);
  put<std::uint64_t>(h.overrides.size());
  for (const auto& o : h.overrides) put_string(o);
  put_string(h.scheme);
  put_string(h.kernel);
  put_string(h.git_commit);
  put(h.time);
  put(h.steps);
}

RestartHeader RestartReader::get_header() {
  RestartHeader h;
  h.parameter_file = get_string();
  const auto n = get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) h.overrides.push_back(get_string());
  h.scheme = get_string();
  h.kernel = get_string();
  h.git_commit = get_string();
  h.time = get<double>();
  h.steps = get<std::uint64_t>();
  return h;
}

const char* RestartReader::take(std::size_t n) {
  if (offset_ + n > buffer_.size()) throw InputError(origin_ + ": restart file ends early (written by another build?)");
  const char* p = buffer_.data() + offset_;
  offset_ += n;
  return p;
}

void write_restart(const std::string& dir, const RestartWriter& writer) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path file = fs::path(dir) / "restart.bin", previous = fs::path(dir) / "restart.prev.bin",
                 temporary = fs::path(dir) / "restart.bin.tmp";
  const std::string& payload = writer.bytes();
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    const std::uint64_t size = payload.size(), sum = checksum(payload.data(), payload.size());
    out.write(magic, sizeof magic);
    out.write(reinterpret_cast<const char*>(&format_version), sizeof format_version);
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.close();
    if (!out) throw InputError(temporary.string() + ": cannot write the restart file");
  }
  // Between these renames restart.bin is missing, and the reader takes restart.prev.bin.
  if (fs::exists(file)) fs::rename(file, previous);
  fs::rename(temporary, file);
}

RestartReader read_restart(const std::string& dir) {
  namespace fs = std::filesystem;
  for (const char* name : {"restart.bin", "restart.prev.bin"}) {
    const fs::path path = fs::path(dir) / name;
    auto payload = intact_payload(path);
    if (!payload.empty()) return RestartReader(std::move(payload), path.string());
  }
  throw InputError(dir + ": no complete restart file (restart.bin or restart.prev.bin)");
}

void remove_restarts(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const char* name : {"restart.bin", "restart.prev.bin", "restart.bin.tmp"}) fs::remove(fs::path(dir) / name, ec);
  if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

}  // namespace arena
