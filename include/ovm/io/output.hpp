// Output folders as one unit (DESIGN.md, "Certificates"): a run writes everything into a
// staging folder beside --out and swaps it into place at the end, so --out holds either the
// complete old output or the complete new one, whatever stops the run.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace ovm {

// A failure to read or write a file (full disk, permissions changed mid-run, ...):
// executables exit with status 3 and leave the old output as it was.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OutputFolder {
 public:
  // Checks `out` and creates an empty staging folder beside it. Throws BadInput when `out`
  // is not a folder, cannot be created, or already holds files that ovmcert did not write
  // (replacing it would delete them); IoError when the staging folder cannot be made.
  explicit OutputFolder(const std::filesystem::path& out);
  ~OutputFolder();  // removes the staging folder unless commit() succeeded
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  // Atomically replaces the target by the staging folder (rename, or an atomic exchange when
  // the target exists) and removes the old output. Throws IoError.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

// The name of the marker file that identifies an ovmcert output folder.
inline constexpr const char* kOutputMarker = ".ovmcert-output";

}  // namespace ovm
