#include "ovm/io/cli.hpp"

#include <charconv>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "ovm/arithmetic/selftest.hpp"
#include "ovm/build_info.hpp"
#include "ovm/io/figure.hpp"
#include "ovm/io/output.hpp"
#include "ovm/io/progress.hpp"

namespace ovm {

void print_summary(const Certificate& c, std::ostream& out) {
  out << c.proof << " (" << c.scenario.name << "): " << to_string(c.verdict()) << "\n";
  for (const Constant& k : c.constants) {
    out << "  " << std::left << std::setw(20) << k.name << " " << fmt_interval(k.value) << "\n";
  }
  for (const Claim& cl : c.claims) {
    out << "  " << std::left << std::setw(20) << cl.id << " " << to_string(cl.verdict) << "\n";
  }
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw BadInput(option + " " + text + ": '" + item + "' is not a number");
    }
    out.push_back(x);
  }
  if (out.empty()) throw BadInput(option + ": empty list");
  return out;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || p != end) {
    throw BadInput("--seed " + text + ": expected an integer in [0, 2^64)");
  }
  return v;
}

std::string version_string() {
  return std::string("ovmcert ") + build_info::version + " (git " + build_info::git + ")";
}

std::string exit_status_help() {
  return "Exit status: 0 every claim proved (for empirical checks: consistent); 1 some claim "
         "refuted or inconclusive; 2 bad input or usage (nothing is written); 3 an internal or "
         "I/O failure (the old output stays as it was); 130 interrupted.";
}

namespace {

// A follower's run: the same validation and computation as the writing process, which reports
// every outcome; here only the exit status.
int follow(const ProofProgram& program, const std::string& scenario_path) {
  try {
    check_rounding();
    const Scenario scenario = load_scenario(scenario_path);
    if (program.validate) program.validate(scenario);
    return passes(program.run(scenario).verdict()) ? kExitProved : kExitNotProved;
  } catch (const BadInput&) {
    return kExitBadInput;
  } catch (const Interrupted&) {
    return kExitInterrupted;
  } catch (const std::exception&) {
    return kExitInternal;
  }
}

// Parses the command line: an exit status where the run ends here (help, version, a usage
// error), else nothing.
std::optional<int> parse_command_line(CLI::App& app, const ProofProgram& program, int argc,
                                      char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return kExitProved;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return kExitProved;
  } catch (const CLI::ParseError& e) {
    std::cerr << program.name << ": " << e.what() << "\n(run " << program.name
              << " --help for usage)\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

// The writing process's run: the certificate into a staging folder renamed into place, every
// failure reported with its exit status.
int run_and_write(const ProofProgram& program, const std::string& scenario_path,
                  const std::string& out_dir, bool quiet) {
  try {
    check_rounding();
    const Scenario scenario = load_scenario(scenario_path);
    if (program.validate) program.validate(scenario);
    OutputFolder output(out_dir);
    const auto start = std::chrono::steady_clock::now();
    Certificate cert = program.run(scenario);
    cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (program.write) {
      program.write(cert, output.staging());
    } else {
      write_certificate(cert, output.staging());
    }
    output.commit();
    if (!quiet) {
      print_summary(cert, std::cout);
      std::cout << "certificate: " << (output.target() / (cert.proof + ".md")).string() << "\n";
    }
    return passes(cert.verdict()) ? kExitProved : kExitNotProved;
  } catch (const BadInput& e) {
    std::cerr << program.name << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const Interrupted& e) {
    std::cerr << program.name << ": " << e.what() << "; the old output in " << out_dir
              << " is unchanged\n";
    return kExitInterrupted;
  } catch (const IoError& e) {
    std::cerr << program.name << ": I/O error: " << e.what() << "; the old output in " << out_dir
              << " is unchanged\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << program.name << ": internal error: " << e.what() << "; the old output in "
              << out_dir << " is unchanged\n";
    return kExitInternal;
  }
}

}  // namespace

int proof_main(int argc, char** argv, const ProofProgram& program) {
  CLI::App app(program.description, program.name);
  std::string scenario_path;
  std::string out_dir;
  bool quiet = false;
  app.add_option("--scenario", scenario_path, "scenario JSON file (see scenarios/default.json)")
      ->required();
  app.add_option("--out", out_dir,
                 "output folder, replaced as a whole when the run succeeds (a new or empty "
                 "folder, or an earlier ovmcert output)")
      ->required();
  app.add_flag("--quiet,-q", quiet, "print nothing but errors (no summary, no progress)");
  app.set_version_flag("--version", version_string());
  app.footer(exit_status_help());
  if (program.add_options) program.add_options(app);
  if (const std::optional<int> done = parse_command_line(app, program, argc, argv)) return *done;
  set_quiet(quiet || program.follower);
  if (program.follower) return follow(program, scenario_path);
  return run_and_write(program, scenario_path, out_dir, quiet);
}

}  // namespace ovm
