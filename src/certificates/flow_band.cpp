#include "ovm/certificates/flow_band.hpp"

#include <cmath>
#include <string>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

namespace {

Interval stiffness(const Params<Interval>& p, const Interval& x) {
  return p.alpha + p.beta / sqr(x);
}

// The band's relative half-width eps(x) is linear on the slab X = [a, c], from eps_in at a to
// the returned eps_out at c (0: none proved). With eps' = (eps_out - eps_in)/(c - a), the edges
// (1 +- eps(x)) n(x) move at ((1 +- eps) n' +- eps' n) y, and the flow points into the band
// when eps b > (1 + eps)^2 |n'| + (1 + eps) |eps'| n (a shrinking band, eps' < 0; a growing
// one only helps, and its term is dropped): checked with eps's range on X. The smallest such
// eps_out of a few candidates is taken, so the band narrows quickly after a wide entry (the
// flow contracts onto the nullcline at the rate b).
double slab_eps(const Params<Interval>& p, const Interval& X, double eps_in, double eps_max,
                double e_min, double& eps_floor) {
  const Jet<Interval> n = y_nullcline(p, Jet<Interval>::variable(X, 1));
  const Interval b = stiffness(p, X);
  if (!(n[0].lo() > 0 && b.lo() > 0)) return 0;
  const double dn = n[1].mag();
  eps_floor = (4.0 * Interval(dn) / b.lo()).hi();
  if (!(eps_floor <= eps_max)) return 0;
  const Interval dx = Interval(X.hi()) - Interval(X.lo());
  for (double e : {eps_floor, eps_in * 1e-3, eps_in * 0.03, eps_in * 0.3, eps_in, 2 * eps_in}) {
    if (e < eps_floor || e < e_min || (e > eps_in && e > eps_max) || !(e < 1)) continue;
    const Interval lo(std::fmin(e, eps_in)), hi(std::fmax(e, eps_in));
    const Interval shrink = e < eps_in ? (Interval(eps_in) - e) / dx : Interval(0.0);
    if ((lo * b - sqr(1.0 + hi) * dn - (1.0 + hi) * shrink * n[0].hi()).lo() > 0) return e;
  }
  return 0;
}

ode::Box<2> band_box(const Params<Interval>& p, const Interval& X, double eps) {
  return {X, y_nullcline(p, X) * (1.0 + Interval(-eps, eps))};
}

// Whether every point (x, y) of the entry box lies in the first slab's band, whose relative
// half-width eps(x) runs linearly from eps_in at a = X.lo() to e at X.hi(): with eps(x) >=
// eps_low for every x of the box, y / n(x) in 1 + [-eps_low, eps_low] suffices.
bool entry_inside(const Interval& X, const ode::Box<2>& entry, const Interval& n0, double eps_in,
                  double e) {
  const Interval along = (Interval(entry[0].hi()) - X.lo()) / (Interval(X.hi()) - X.lo());
  const double at_hi = (Interval(eps_in) + (Interval(e) - eps_in) * along).lo();
  const Interval eps_low(std::fmin(eps_in, at_hi));
  return entry[1].lo() >= ((1.0 - eps_low) * n0).hi() &&
         entry[1].hi() <= ((1.0 + eps_low) * n0).lo();
}

}  // namespace

bool band_worthwhile(const Params<Interval>& p, const ode::Box<2>& entry, const BandOptions& o) {
  try {
    const Interval xi = x_inf(p);
    return entry[1].lo() > 0 && entry[0].lo() > 0 && entry[0].hi() < xi.lo() / 2 &&
           stiffness(p, entry[0]).lo() > o.stiff * stiffness(p, xi).hi();
  } catch (const DomainError&) {
    return false;
  }
}

namespace {

// The first band's relative half-width: the entry box's y / n(x) in 1 + [-eps, eps] with a
// margin of 1.5; 0 (with the reason in why) when farther than o.eps_entry.
double entry_eps(const ode::Box<2>& entry, const Interval& n0, const BandOptions& o,
                 std::string& why) {
  const Interval q = entry[1] / n0;
  const double eps = 1.5 * std::fmax(1.0 - q.lo(), q.hi() - 1.0) + 1e-300;
  // eps < 1 keeps y > 0 in the band.
  if (!(eps <= o.eps_entry && eps < 1)) {
    why = "the entry box is farther than " + fmt_short(o.eps_entry) +
          " (relative) from the nullcline";
    return 0;
  }
  return eps;
}

// Where the band has got to: the solution enters the current slab [a, .] in `from`, where
// the band's relative half-width is eps.
struct BandFront {
  Interval from;
  double a;
  double eps;
};

// The next slab [a, c] of the band, c = max(a, from.hi) growth, while the flow is stiff up
// to x_stop: false (with the reason in band.why) where the band ends.
bool add_slab(const Params<Interval>& p, const ode::Box<2>& entry, const Interval& n0,
              const BandOptions& o, double x_stop, double b_stop, BandFront& at,
              TrappingBand& band) {
  const double a = at.a, eps = at.eps;
  const double c = std::fmax(a, at.from.hi()) * o.growth;
  if (!(c > at.from.hi()) || c > x_stop || stiffness(p, Interval(c)).lo() < b_stop) {
    band.why = "the flow is no longer stiff at x = " + fmt_short(a);
    return false;
  }
  const Interval X(a, c);
  double floor = 0;
  double e = slab_eps(p, X, eps, o.eps_max, 0.0, floor);
  // A box entering the first slab: where the band narrows too fast for the box's far end,
  // a band that does not narrow on that slab.
  if (band.slabs.empty() && e != 0 && !entry_inside(X, entry, n0, eps, e)) {
    e = slab_eps(p, X, eps, o.eps_max, eps, floor);
  }
  if (e == 0) {
    band.why = "no band of relative width <= " + fmt_short(o.eps_max) + " is proved on [" +
               fmt_short(a) + ", " + fmt_short(c) + "]";
    return false;
  }
  BandSlab s;
  s.x = X;
  s.eps = e;
  s.over = band_box(p, X, std::fmax(e, eps));
  if (band.slabs.empty()) {
    band.eps_entry = eps;
    if (!entry_inside(X, entry, n0, eps, e)) {
      band.why = "the entry box is not inside the band";
      return false;
    }
  }
  if (!(s.over[1].lo() > 0)) {
    band.why = "the band reaches y <= 0";
    return false;
  }
  s.exit = band_box(p, Interval(c), e);
  s.duration = (Interval(c) - at.from) / s.over[1];
  band.duration = band.duration + s.duration;
  band.slabs.push_back(s);
  at = {Interval(c), c, e};
  return true;
}

}  // namespace

TrappingBand trapping_band(const Params<Interval>& p, const ode::Box<2>& entry,
                           const BandOptions& o) {
  TrappingBand band;
  band.duration = Interval(0.0);
  try {
    if (!band_worthwhile(p, entry, o)) {
      band.why = "not near collision (needs y > 0, x < x_inf/2 and a stiff flow)";
      return band;
    }
    const Interval xi = x_inf(p);
    const double x_stop = xi.lo() / 2;
    const double b_stop = o.stiff * stiffness(p, xi).hi();
    // The entry box must lie in the first band: y / n(x) in 1 + [-eps, eps].
    const Interval n0 = y_nullcline(p, entry[0]);
    if (!(n0.lo() > 0)) {
      band.why = "the nullcline is not above y = 0 at the entry";
      return band;
    }
    const double eps = entry_eps(entry, n0, o, band.why);
    if (eps == 0) return band;
    BandFront at{entry[0], entry[0].lo(), eps};
    while (static_cast<int>(band.slabs.size()) < o.max_slabs &&
           add_slab(p, entry, n0, o, x_stop, b_stop, at, band)) {
    }
  } catch (const DomainError& err) {
    band.why = std::string("trapping band: ") + err.what();
  }
  return band;
}

}  // namespace ovm
