#include "ovm/cli.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "ovm/selftest.hpp"

namespace ovm {

bool ensure_writable_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
    throw BadInput("--out " + dir.string() + " exists and is not a directory");
  }
  const bool created = std::filesystem::create_directories(dir, ec);
  if (ec) throw BadInput("--out " + dir.string() + " cannot be created: " + ec.message());
  const std::filesystem::path probe =
      dir / (".ovm-write-probe." + std::to_string(static_cast<long>(::getpid())));
  {
    std::ofstream out(probe);
    if (!out) {
      if (created) std::filesystem::remove(dir, ec);
      throw BadInput("--out " + dir.string() + " is not writable");
    }
  }
  std::filesystem::remove(probe, ec);
  return created;
}

void print_summary(const Certificate& c, std::ostream& out) {
  out << c.proof << " (" << c.scenario.name << "): " << to_string(c.verdict()) << "\n";
  for (const Constant& k : c.constants) {
    out << "  " << std::left << std::setw(20) << k.name << " " << fmt_interval(k.value) << "\n";
  }
  for (const Claim& cl : c.claims) {
    out << "  " << std::left << std::setw(20) << cl.id << " " << to_string(cl.verdict) << "\n";
  }
}

int proof_main(int argc, char** argv, const ProofProgram& program) {
  CLI::App app(program.description, program.name);
  std::string scenario_path;
  std::string out_dir;
  bool quiet = false;
  app.add_option("--scenario", scenario_path, "scenario JSON file (see scenarios/default.json)")
      ->required();
  app.add_option("--out", out_dir, "output directory for the certificate")->required();
  app.add_flag("--quiet,-q", quiet, "print nothing but errors");
  if (program.add_options) program.add_options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return kExitProved;
  } catch (const CLI::ParseError& e) {
    std::cerr << program.name << ": " << e.what() << "\n(run " << program.name
              << " --help for usage)\n";
    return kExitBadInput;
  }
  try {
    check_rounding();
    const Scenario scenario = load_scenario(scenario_path);
    if (program.validate) program.validate(scenario);
    ensure_writable_dir(out_dir);
    const auto start = std::chrono::steady_clock::now();
    Certificate cert = program.run(scenario);
    cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (program.write) {
      program.write(cert, out_dir);
    } else {
      write_certificate(cert, out_dir);
    }
    if (!quiet) {
      print_summary(cert, std::cout);
      std::cout << "certificate: "
                << (std::filesystem::path(out_dir) / (cert.proof + ".md")).string() << "\n";
    }
    return passes(cert.verdict()) ? kExitProved : kExitNotProved;
  } catch (const BadInput& e) {
    std::cerr << program.name << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << program.name << ": internal error: " << e.what() << "\n";
    return kExitNotProved;
  }
}

}  // namespace ovm
