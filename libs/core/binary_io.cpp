#include "core/binary_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace rdip {

namespace {
std::string os_error(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}
}  // namespace

Status write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error{os_error("cannot create", tmp)};
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Error e{os_error("cannot write", tmp)};
      ::close(fd);
      ::unlink(tmp.c_str());
      return e;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    Error e{os_error("cannot flush", tmp)};
    ::unlink(tmp.c_str());
    return e;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    Error e{os_error("cannot rename to", path)};
    ::unlink(tmp.c_str());
    return e;
  }
  // Make the rename itself durable.
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Status::Ok();
}

Result<std::vector<std::uint8_t>> read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Error{os_error("cannot open", path)};
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) return Error{os_error("cannot read", path)};
  return bytes;
}

Status can_write_beside(const std::string& path) {
  const std::string probe = path + ".probe-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "wx");
  if (!f) return Error{"cannot write '" + path + "': " + std::strerror(errno)};
  std::fclose(f);
  std::remove(probe.c_str());
  return Status::Ok();
}

Status cut_curve(const std::string& path, long long iteration) {
  std::ifstream old_curve(path);
  std::string text, line;
  for (int row = 0; std::getline(old_curve, line); ++row) {
    char* end = nullptr;
    const long long it = std::strtoll(line.c_str(), &end, 10);
    const bool numbered = end != line.c_str() && (*end == ',' || *end == '\0');
    if (line.empty()) continue;
    if (row == 0 || !numbered || it <= iteration) text += line + "\n";
  }
  old_curve.close();
  return write_text_atomically(path, text);
}

}  // namespace rdip
