// The common command line of every certification executable: --scenario, --out, --quiet,
// --help, --version; bad input gets one clear message and exit status 2 before any file is
// written; the output folder is replaced as one unit (output.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"

namespace ovm {

inline constexpr int kExitProved = 0;
inline constexpr int kExitNotProved = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;  // an internal or I/O failure
inline constexpr int kExitInterrupted = 130;

struct ProofProgram {
  std::string name;         // the executable, e.g. "certify-constants"
  std::string description;  // one paragraph for --help
  // Optional: extra options, and their validation (throw BadInput) before anything is written.
  std::function<void(CLI::App&)> add_options;
  std::function<void(const Scenario&)> validate;
  std::function<Certificate(const Scenario&)> run;
  // Optional: writes the outputs (default: write_certificate). Runs only after `run`.
  std::function<void(const Certificate&, const std::filesystem::path&)> write;
  // Another process writes the outputs (an MPI rank other than 0): validate and run only;
  // nothing is written or printed, not even an error (that process reports it).
  bool follower = false;
};

int proof_main(int argc, char** argv, const ProofProgram& program);

// Option values shared by the executables; each throws BadInput naming the option.
// "0.5,1,2" -> {0.5, 1, 2}.
std::vector<double> parse_number_list(const std::string& text, const std::string& option);
// A seed: an integer in [0, 2^64) in decimal; nothing is wrapped or truncated.
std::uint64_t parse_seed(const std::string& text);

// "ovmcert 0.1.0 (git abc123)": what --version prints.
std::string version_string();
// The exit statuses, for --help.
std::string exit_status_help();

// A short table of the constants and claim verdicts.
void print_summary(const Certificate& c, std::ostream& out);

}  // namespace ovm
