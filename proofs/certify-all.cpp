// certify-all: the driver. Runs every registered proof on a scenario and writes each proof's
// certificate plus report.md, report.json and constants.tex.
#include <iostream>

#include "ovm/cli.hpp"
#include "ovm/registry.hpp"

int main(int argc, char** argv) {
  std::vector<ovm::Certificate> parts;
  ovm::ProofProgram program;
  program.name = "certify-all";
  program.description =
      "Run every certification of ovmcert on a scenario and assemble the report: each proof's "
      "OUT/<proof>.json and .md, then OUT/report.md, OUT/report.json and OUT/constants.tex. "
      "Exit 0: every claim proved (or, for empirical checks, consistent); 1: otherwise; "
      "2: bad input.";
  program.run = [&](const ovm::Scenario& s) {
    for (const ovm::RegisteredProof& p : ovm::registered_proofs()) {
      std::cerr << "certify-all: running " << p.name << " ..." << std::endl;
      const auto start = std::chrono::steady_clock::now();
      parts.push_back(p.run(s));
      parts.back().seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return ovm::assemble_report(s, parts);
  };
  program.write = [&](const ovm::Certificate& report, const std::filesystem::path& out) {
    const auto& proofs = ovm::registered_proofs();
    for (std::size_t i = 0; i < parts.size(); ++i) proofs[i].write(parts[i], out);
    ovm::write_certificate(report, out);
    ovm::write_file_atomic(out / "constants.tex", ovm::constants_tex(report));
  };
  return ovm::proof_main(argc, argv, program);
}
