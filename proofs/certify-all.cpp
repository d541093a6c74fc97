// certify-all: the driver. Runs every registered proof on a scenario and writes each proof's
// certificate plus report.md, report.json and constants.tex.
#include <algorithm>
#include <chrono>
#include <iostream>

#include "ovm/certificates/blueprint.hpp"
#include "ovm/certificates/part_claims.hpp"
#include "ovm/certificates/registry.hpp"
#include "ovm/io/cli.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/provers/parallel.hpp"

namespace {

void add_all_options(CLI::App& app, std::string& tex_prefix, int& threads) {
  app.add_option("--tex-prefix", tex_prefix,
                 "first letters of every macro in constants.tex (default ovm), so that the "
                 "constants of two scenarios can be \\input into one paper");
  app.add_option("--threads", threads,
                 "the parts, and the tasks inside them, run on this many threads (the report "
                 "does not depend on it; default 2)");
}

// Every option of every part, before any part runs.
void validate_all(const ovm::Scenario& s, const std::string& tex_prefix, int threads) {
  ovm::validate_tex_prefix(tex_prefix);
  if (threads < 1 || threads > 64) {
    throw ovm::BadInput("--threads must be in [1, 64], got " + std::to_string(threads));
  }
  for (const ovm::RegisteredProof& p : ovm::registered_proofs()) p.validate(s);
}

// The parts another part computes on its way (RegisteredProof::held): not run by themselves.
bool held_by_another(const std::string& name) {
  for (const ovm::RegisteredProof& p : ovm::registered_proofs()) {
    if (std::find(p.held.begin(), p.held.end(), name) != p.held.end()) return true;
  }
  return false;
}

// Runs part `i` into its slot of `parts`, and the parts it holds into theirs.
void run_part(const ovm::Scenario& s, std::size_t i, std::vector<ovm::Certificate>& parts) {
  const auto& proofs = ovm::registered_proofs();
  const ovm::RegisteredProof& p = proofs[i];
  ovm::progress_note("certify-all: running " + p.name + " ...");
  const auto start = std::chrono::steady_clock::now();
  std::vector<ovm::Certificate> got;
  if (p.run_held) {
    got = p.run_held(s);
  } else {
    got.push_back(p.run(s));
  }
  got[0].seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  parts[i] = std::move(got[0]);
  for (std::size_t h = 0; h < p.held.size(); ++h) {
    for (std::size_t j = 0; j < proofs.size(); ++j) {
      if (proofs[j].name == p.held[h]) parts[j] = std::move(got[h + 1]);
    }
  }
}

// The parts are independent: they run as tasks of one pool of --threads threads (which the
// tasks inside each part share), the longest (the simulation) first, each into its own slot,
// so the report does not depend on --threads.
std::vector<ovm::Certificate> run_parts(const ovm::Scenario& s, int threads) {
  const auto& proofs = ovm::registered_proofs();
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < proofs.size(); ++i) {
    if (held_by_another(proofs[i].name)) continue;
    if (proofs[i].name == "stochastic") {
      order.insert(order.begin(), i);
    } else {
      order.push_back(i);
    }
  }
  std::vector<ovm::Certificate> parts(proofs.size());
  ovm::parallel_for(static_cast<int>(order.size()), threads,
                    [&](int k) { run_part(s, order[static_cast<std::size_t>(k)], parts); });
  return parts;
}

// The parts' files side by side, a thread each (each writes its own; the figures are drawn
// by child processes that mostly wait), unless --threads 1.
void write_all(const std::vector<ovm::Certificate>& parts, const ovm::Certificate& report,
               const std::filesystem::path& out, const std::string& tex_prefix, int threads) {
  const auto& proofs = ovm::registered_proofs();
  const int n = static_cast<int>(parts.size());
  ovm::parallel_for(n, threads == 1 ? 1 : n, [&](int i) {
    proofs[static_cast<std::size_t>(i)].write(parts[static_cast<std::size_t>(i)], out);
  });
  ovm::write_certificate(report, out);
  ovm::write_blueprint(report, out);  // blueprint.md/.dot, errata.md/.tex
  ovm::write_file_atomic(out / "constants.tex", ovm::constants_tex(parts, tex_prefix));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<ovm::Certificate> parts;
  ovm::ProofProgram program;
  program.name = "certify-all";
  program.description =
      "Run every certification of ovmcert on a scenario and assemble the report: each proof's "
      "OUT/<proof>.json and .md, then OUT/report.md, OUT/report.json, OUT/constants.tex, the "
      "blueprint of the paper "
      "(OUT/blueprint.md, .dot) and its errata (OUT/errata.md, .tex).";
  std::string tex_prefix = "ovm";
  int threads = 2;
  program.add_options = [&](CLI::App& app) { add_all_options(app, tex_prefix, threads); };
  program.validate = [&](const ovm::Scenario& s) { validate_all(s, tex_prefix, threads); };
  program.run = [&](const ovm::Scenario& s) {
    parts = run_parts(s, threads);
    // A claim that uses a claim of another part is proved only when that one is.
    ovm::resolve_uses_across_parts(parts);
    return ovm::assemble_report(s, parts);
  };
  program.write = [&](const ovm::Certificate& report, const std::filesystem::path& out) {
    write_all(parts, report, out, tex_prefix, threads);
  };
  return ovm::proof_main(argc, argv, program);
}
