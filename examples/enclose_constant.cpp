// Example: enclose a constant of the paper for parameters of one's own, with the library's
// interval arithmetic and the model templates (no executable involved).
//   enclose_constant ALPHA BETA D V0 X0 Y0   (decimal strings; default: the paper's default)
#include <iostream>

#include "ovm/arithmetic/selftest.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/io/scenario.hpp"

int main(int argc, char** argv) {
  ovm::check_rounding();  // the soundness of everything below rests on it
  nlohmann::json j = ovm::default_scenario().to_json();
  if (argc == 7) {
    const char* names[] = {"alpha", "beta", "d", "v0", "x0", "y0"};
    for (int i = 0; i < 6; ++i) j[names[i]] = argv[i + 1];
  } else if (argc != 1) {
    std::cerr << "usage: enclose_constant [ALPHA BETA D V0 X0 Y0]\n";
    return 2;
  }
  try {
    const ovm::Certificate c = ovm::certify_constants(ovm::parse_scenario(j, "arguments"));
    for (const char* name : {"x_inf", "ybar", "phi_lower", "varpi_dagger"}) {
      const ovm::Constant* k = c.constant(name);
      std::cout << name << " in " << ovm::fmt_interval(k->value) << "  ("
                << ovm::certain_digits_latex(k->value) << ")\n";
    }
    std::cout << "constants certificate: " << ovm::to_string(c.verdict()) << "\n";
    return ovm::passes(c.verdict()) ? 0 : 1;
  } catch (const ovm::BadInput& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
