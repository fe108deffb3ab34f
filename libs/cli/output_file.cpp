#include "output_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace rdip::cli {

Status write_output(const std::string& path, const std::function<void(std::FILE*)>& write) {
  if (path.empty()) {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      return Error{std::string("writing standard output failed: ") + std::strerror(errno)};
    return Status::Ok();
  }

  // Beside the target, so that the rename stays within one file system and is atomic; "x"
  // (O_EXCL) so that a stray file of that name is never overwritten.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wx");
  if (!f) return Error{"cannot write '" + path + "': " + std::strerror(errno)};
  // Takes the reason from errno before remove() can change it.
  auto fail = [&](const std::string& what) {
    Error e{what + ": " + std::strerror(errno)};
    std::remove(tmp.c_str());
    return e;
  };
  write(f);
  if (std::fflush(f) != 0 || std::ferror(f)) {
    Error e = fail("writing '" + path + "' failed");
    std::fclose(f);
    return e;
  }
  if (std::fclose(f) != 0) return fail("writing '" + path + "' failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return fail("cannot replace '" + path + "' by '" + tmp + "'");
  return Status::Ok();
}

Status output_is_not_an_input(const std::string& out, const std::string& option, const std::vector<std::string>& inputs) {
  if (out.empty()) return Status::Ok();
  for (const std::string& in : inputs) {
    std::error_code ec;  // either missing: not the same file
    if (!in.empty() && std::filesystem::equivalent(out, in, ec))
      return Error{option + " '" + out + "' is the input '" + in + "': give another " + option};
  }
  return Status::Ok();
}

}  // namespace rdip::cli
