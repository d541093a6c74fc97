// The constants certificate (MATH.md, "Constants"): x_inf, h0, ybar, xbar, x_dagger,
// phi_lower, varpi_dagger, delta_bar, f_sup, fprime_bound_paper, fprime_sup, and the claims
// E:equil, R:Pstructure, P:explicitformula, E:levelsetscompact, E:fbound, E:fprimebound.
#pragma once

#include <string>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/certificates/claim_graph.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/params.hpp"
#include "ovm/provers/prover.hpp"

namespace ovm {

// The root of P(x) = h0 + 1 on (x_inf, inf), after E:hcircdef, with its proof: the Krawczyk
// test and zero exclusion, or over a parameter box where they fail the bracket (`bracket`):
// P increasing beyond x_inf for every parameter (R:Pstructure's test), krawczyk.root = [L, U]
// with P(L) < h0 + 1 < P(U), U > x_inf, so xbar > x_inf by construction.
struct XbarResult {
  KrawczykResult krawczyk;
  ExclusionResult left, right;  // no root on (x_inf, X.lo] and on [X.hi, inf)
  bool bracket = false;
  bool proved() const { return krawczyk.proved && left.proved && right.proved; }
};
XbarResult certify_xbar(const Params<Interval>& p);

// sup |f'| over R: lo from a rigorously evaluated point, hi from branch and bound.
MaximumResult certify_fprime_sup(const Params<Interval>& p);

// Each claim is one function (claim_graph.hpp); constants_claim_decls() are their
// declarations (with the identity checks, which a run has only for a point scenario).
std::vector<ClaimDecl> constants_claim_decls();
Certificate certify_constants(const Scenario& s);

// The constant names of the constants certificate, in order.
const std::vector<std::string>& constant_names();

// A user's claim about a certified constant, "NAME < DECIMAL" (also <=, >, >=), e.g.
// "ybar < 1.99". parse_bound_claim throws BadInput on a malformed claim or unknown name.
struct BoundClaim {
  std::string name, op, bound;
  std::string text() const { return name + " " + op + " " + bound; }
};
BoundClaim parse_bound_claim(const std::string& text);
// proved only when the enclosure implies it; refuted only when it implies the negation.
Claim check_bound_claim(const Certificate& c, const BoundClaim& claim);

}  // namespace ovm
