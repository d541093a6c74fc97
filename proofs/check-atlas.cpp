// check-atlas: re-verifies a saved atlas.json independently of certify-atlas's search.
#include <fstream>
#include <sstream>

#include "ovm/certificates/atlas_check.hpp"
#include "ovm/io/cli.hpp"

int main(int argc, char** argv) {
  std::string atlas_path;
  int threads = 1;
  nlohmann::json atlas;
  ovm::ProofProgram program;
  program.name = "check-atlas";
  program.description =
      "Check a saved atlas (certify-atlas's OUT/atlas.json) against the box of --scenario: "
      "rebuild the tree from the box and the split records and require that the pieces tile "
      "the box exactly (no gap, no overlap beyond shared faces, every bound as the tree "
      "gives it); re-run the provers on every piece that a verdict rests on and require the "
      "recorded verdicts, margins and constants bit for bit; derive the whole-box verdicts "
      "again. Writes OUT/check-atlas.json and .md. Exit 0: the atlas is sound and proves every "
      "claim on the whole box; 1: tampered or inconsistent (atlas:* refuted, with the first "
      "discrepancy) or some claim not proved everywhere; 2: bad input.";
  program.add_options = [&](CLI::App& app) {
    app.add_option("--atlas", atlas_path, "the atlas.json to check")->required();
    app.add_option("--threads", threads, "threads for the re-verification (default 1)");
  };
  program.validate = [&](const ovm::Scenario&) {
    if (threads < 1 || threads > 1024) {
      throw ovm::BadInput("--threads must be in [1, 1024], got " + std::to_string(threads));
    }
    std::ifstream in(atlas_path);
    if (!in) throw ovm::BadInput("cannot read --atlas " + atlas_path);
    std::stringstream buf;
    buf << in.rdbuf();
    try {
      atlas = nlohmann::json::parse(buf.str());
    } catch (const nlohmann::json::parse_error& e) {
      throw ovm::BadInput("--atlas " + atlas_path + " is not valid JSON: " + e.what());
    }
    if (!atlas.is_object() || !atlas.contains("atlas") || !atlas.contains("claims")) {
      throw ovm::BadInput("--atlas " + atlas_path + " is not an atlas.json of certify-atlas");
    }
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::atlas::check_atlas(atlas, s, threads); };
  return ovm::proof_main(argc, argv, program);
}
