#include "atomic_file.hpp"

#include <fmt/format.h>
#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include "interrupt_cleanup.hpp"

namespace qbal::cli {

namespace fs = std::filesystem;

fs::path temporary_beside(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create directory {}: {}", dir.string(), ec.message()));
  return dir / fmt::format(".{}.tmp-{}-{}", path.filename().string(), ::getpid(), std::random_device{}());
}

// Writes `tmp` (the temporary of `path`); removes it and rethrows on any failure.
void write_temporary(const fs::path& tmp, const fs::path& path, const std::function<void(std::ostream&)>& write) {
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
    write(out);
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("writing {} failed (disk full?)", path.string()));
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_beside(path);
  const RemoveOnInterrupt interrupted(tmp);
  write_temporary(tmp, path, write);
  try {
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  write_file_atomically(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

}  // namespace qbal::cli
