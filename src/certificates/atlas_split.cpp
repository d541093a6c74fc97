// Which side of a piece the atlas halves (atlas.hpp, split_for): the side whose halving
// narrows the quantities the open parts' enclosures are built from the most.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "ovm/certificates/atlas.hpp"
#include "ovm/model/model.hpp"

namespace ovm::atlas {

namespace {

using Driver = std::function<Interval(const Params<Interval>&)>;

// The closed forms of the model that the parts' provers build their enclosures from.
const std::map<std::string, Driver>& drivers() {
  static const std::map<std::string, Driver> all = {
      {"alpha", [](const Params<Interval>& p) { return p.alpha; }},
      {"beta", [](const Params<Interval>& p) { return p.beta; }},
      {"x_inf", [](const Params<Interval>& p) { return x_inf(p); }},  // E:equil
      {"ybar", [](const Params<Interval>& p) { return ybar(p); }},
      {"x_dagger", [](const Params<Interval>& p) { return x_dagger(p); }},
      {"phi_lower", [](const Params<Interval>& p) { return phi_lower(p); }},
      {"varpi_dagger", [](const Params<Interval>& p) { return varpi_dagger(p); }}};
  return all;
}

// Per part, the drivers of its claims: x_inf (E:equil, R:Pstructure, E:xbar), ybar (h0:
// E:xbar), alpha and beta (f: E:fprimebound) for the constants; the barrier's constants
// (E:stochasticbarrier: phi_dagger(-ybar) = x_dagger; E:philowerbound; the transition width
// varpi_dagger of E:phibds and E:digammaclaim, the scale of digamma there) for the barrier and
// the region; x_- = min{x0, x_inf} and ybar for the flow lemmas. An unknown part: all.
std::vector<std::string> drivers_of(const std::string& part) {
  if (part == "constants") return {"alpha", "beta", "x_inf", "ybar"};
  if (part == "barrier" || part == "region") {
    return {"alpha", "beta", "x_dagger", "ybar", "phi_lower", "varpi_dagger"};
  }
  if (part == "flow") return {"alpha", "beta", "x_inf", "x_dagger", "ybar"};
  std::vector<std::string> out;
  for (const auto& [name, g] : drivers()) out.push_back(name);
  return out;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// The relative width of driver g over the box `one` (one side kept, the others points) against
// its magnitude at the centre: +inf where the formula leaves its domain.
double relative_width(const Driver& g, const Box& one, const Box& centre) {
  try {
    const double scale = g(params_of(centre)).mag();
    const double w = g(params_of(one)).width();
    return scale > 0 && std::isfinite(w) ? w / scale : kInf;
  } catch (const DomainError&) {
    return kInf;
  }
}

bool splittable(const Box& root, const Box& b, int k, double* at) {
  if (root[k].is_point()) return false;
  const double m = b[k].lo() + (b[k].hi() - b[k].lo()) / 2;
  *at = m;
  return m > b[k].lo() && m < b[k].hi();
}

}  // namespace

std::array<double, 6> split_scores(const Box& b, const std::vector<std::string>& open_parts) {
  std::vector<std::string> names;
  for (const std::string& part : open_parts) {
    for (const std::string& d : drivers_of(part)) {
      if (std::find(names.begin(), names.end(), d) == names.end()) names.push_back(d);
    }
  }
  Box centre = b;
  for (Interval& x : centre) x = Interval(x.mid());
  // Less the rounding width of the drivers at the centre, so that a point side scores 0.
  auto summed = [&](const Box& one) {
    double sum = 0;
    for (const std::string& d : names) sum += relative_width(drivers().at(d), one, centre);
    return sum;
  };
  const double floor = summed(centre);
  std::array<double, 6> score{};
  for (int k = 0; k < 6; ++k) {
    Box one = centre;
    one[k] = b[k];
    score[k] = std::fmax(summed(one) - floor, 0.0);
  }
  return score;
}

int split_for(const Box& root, const Box& b, const std::vector<std::string>& open_parts,
              double* at) {
  const std::array<double, 6> score = split_scores(b, open_parts);
  int best = -1;
  double m = 0;
  for (int k = 0; k < 6; ++k) {
    if (splittable(root, b, k, &m) && score[k] > 0 && (best < 0 || score[k] > score[best])) {
      best = k;
      *at = m;
    }
  }
  // No driver depends on a splittable side: the widest relative to the root.
  return best >= 0 ? best : split_choice(root, b, at);
}

}  // namespace ovm::atlas
