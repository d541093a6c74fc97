// Figures: gnuplot started with an argument vector (never through a shell), in the folder
// that holds its script and data, with its outcome reported as it happened.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace ovm {

// Raised when the user interrupts a run (SIGINT reached a child program we were waiting for);
// executables exit with status 130 and leave their old output untouched.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FigureOutcome {
  bool drawn = false;  // the PNG exists and gnuplot exited with status 0
  std::string note;    // when not drawn: why, as a sentence for the Markdown page
};

// Runs `gnuplot SCRIPT` with `dir` as its working directory and checks that `png` (a file
// name inside `dir`) was written. No shell is involved, so no path or name is ever parsed as
// a command. A missing gnuplot, a failure (exit status, signal, missing PNG) and an
// interruption are told apart: the first two give drawn = false with the reason; SIGINT
// throws Interrupted, and a partial PNG is removed.
FigureOutcome run_gnuplot(const std::filesystem::path& dir, const std::string& script,
                          const std::string& png);

// The same for any drawing program: runs `program ARGS...` (found on PATH, no shell) in `dir`
// and checks that it wrote `product` there; outcomes and SIGINT as for run_gnuplot.
FigureOutcome run_figure_program(const std::filesystem::path& dir, const std::string& program,
                                 const std::vector<std::string>& args, const std::string& product);

// The first executable named `program` on PATH, or an empty path.
std::filesystem::path find_on_path(const std::string& program);

}  // namespace ovm
