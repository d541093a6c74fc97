#include "ovm/io/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ovm/io/scenario.hpp"

namespace fs = std::filesystem;

namespace ovm {

namespace {

std::string staging_prefix(const fs::path& target) {
  return "." + target.filename().string() + ".ovm-staging-";
}

// An existing folder may be replaced only when it is empty or an earlier ovmcert output: it
// has the marker or, for outputs older than the marker, it holds nothing but files of the kinds
// ovmcert writes, one of them a certificate with an ovmcert schema.
bool replaceable(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_empty(dir, ec)) return true;
  if (fs::exists(dir / kOutputMarker, ec)) return true;
  bool certificate = false;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".json" && ext != ".md" && ext != ".tex" && ext != ".png" &&
                                 ext != ".dat" && ext != ".gp")) {
      return false;
    }
    if (ext != ".json") continue;
    std::ifstream in(e.path());
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    certificate =
        certificate || (j.is_object() && j.contains("schema") && j["schema"].is_string() &&
                        j["schema"].get<std::string>().starts_with("ovmcert/"));
  }
  return certificate && !ec;
}

// Staging folders left by runs that were killed: their process is gone.
void sweep_stale(const fs::path& parent, const std::string& prefix) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      fs::remove_all(e.path(), ec);
    }
  }
}

}  // namespace

OutputFolder::OutputFolder(const fs::path& out) {
  if (out.empty()) throw BadInput("--out: an empty path");
  fs::path t = fs::absolute(out).lexically_normal();
  if (!t.has_filename()) t = t.parent_path();
  if (t == t.root_path() || t.filename() == "." || t.filename() == "..") {
    throw BadInput("--out " + out.string() + " cannot be replaced as a whole; name a folder");
  }
  target_ = t;
  std::error_code ec;
  const fs::file_status st = fs::status(target_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) {
      throw BadInput("--out " + out.string() + " exists and is not a directory");
    }
    if (!replaceable(target_)) {
      throw BadInput("--out " + out.string() +
                     " already holds files that ovmcert did not write; ovmcert replaces its "
                     "output folder as a whole, so name a new or empty folder");
    }
  }
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent)) {
    throw BadInput("--out " + out.string() + ": cannot create " + parent.string() + ": " +
                   (ec ? ec.message() : "not a directory"));
  }
  const std::string prefix = staging_prefix(target_);
  sweep_stale(parent, prefix);
  static std::atomic<int> counter{0};
  staging_ = parent / (prefix + std::to_string(static_cast<long>(::getpid())) + "-" +
                       std::to_string(counter++));
  if (!fs::create_directory(staging_, ec) || ec) {
    const std::string why = ec ? ec.message() : "it already exists";
    if (ec == std::errc::permission_denied || ec == std::errc::read_only_file_system) {
      throw BadInput("--out " + out.string() + ": cannot write in " + parent.string() + ": " + why);
    }
    throw IoError("cannot create the staging folder " + staging_.string() + ": " + why);
  }
  std::ofstream marker(staging_ / kOutputMarker);
  marker << "This folder was written by ovmcert as one unit; it is replaced as a whole.\n";
  if (!marker.flush()) {
    fs::remove_all(staging_, ec);
    throw IoError("cannot write in the staging folder " + staging_.string());
  }
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputFolder::commit() {
  // A fresh target: a plain rename. An existing one (or one a concurrent run has just
  // created): exchange the two folders atomically, then remove the old output.
  if (::rename(staging_.c_str(), target_.c_str()) == 0) {
    committed_ = true;
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY) {
    throw IoError("cannot move the new output into " + target_.string() + ": " +
                  std::strerror(errno));
  }
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
    throw IoError("cannot exchange the new output with " + target_.string() + ": " +
                  std::strerror(errno));
  }
  committed_ = true;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // now the old output
}

}  // namespace ovm
