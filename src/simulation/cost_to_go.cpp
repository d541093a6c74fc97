#include "ovm/simulation/cost_to_go.hpp"

#include <algorithm>
#include <cmath>

#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/parallel.hpp"

namespace ovm::ams {

namespace {

// Beyond this action per level a state is hopeless: V's terminal value off the event's set and
// the reach of the control search (|c| <= sqrt(2 kActionCap / D)).
constexpr double kActionCap = 40;
constexpr int kControlSteps = 8;  // the coarse controls c_j = C (j/M)|j/M|, |j| <= M
constexpr int kGoldenSteps = 12;  // golden-section refinements around the best c_j
constexpr int kPotentialNodes = 8192;

// The x where P = h on (0, x_inf) (below: toward the leader) or on (x_inf, inf) (beyond), P being
// monotone on each side (R:Pstructure), by bisection in double.
double level_crossing(const Params<double>& p, double h, bool beyond) {
  const double xi = x_inf(p);
  double a = beyond ? xi : 0.0, b = beyond ? 2.0 * xi + 1.0 : xi;
  while (beyond && potential(p, b) < h) b = 2.0 * b;
  for (int i = 0; i < 200 && b - a > 1e-14 * b; ++i) {
    const double m = 0.5 * (a + b);
    ((potential(p, m) < h) == beyond ? a : b) = m;
  }
  return 0.5 * (a + b);
}

}  // namespace

CostToGo::CostToGo(const Config& c, int threads, const CostToGoGrid& g)
    : c_(c), g_(g), D_(static_cast<double>(c.steps) * c.dt / g.levels) {
  validate(c);
  if (g.nx < 2 || g.ny < 2 || g.levels < 2) throw BadInput("cost to go: a grid of >= 2 nodes");
  const Params<double>& p = c.p;
  const double xi = x_inf(p);
  if (c.event == Event::exceedance) {
    // The set H <= h_exceed: P >= 0 gives |y| <= sqrt(2 h); x runs from where P = h toward the
    // leader (or 2% of x_inf when P stays below h down to 0) to xbar.
    x_lo_ = potential(p, 0.0) > c.h_exceed ? level_crossing(p, c.h_exceed, false) : 0.02 * xi;
    x_hi_ = level_crossing(p, c.h_exceed, true);
    y_hi_ = std::sqrt(2.0 * c.h_exceed);
  } else {
    // Paths that creep up to the leader keep |y| small (beta y/x^2 brakes them): |y| up to
    // |y0| + ybar, x from r to twice the larger of x0 and x_inf.
    x_lo_ = c.r;
    x_hi_ = 2.0 * std::max(p.x0, xi);
    y_hi_ = std::fabs(p.y0) + std::sqrt(2.0 * (h0(p) + 1.0));
  }
  hy_ = 2.0 * y_hi_ / (g.ny - 1);
  if (c.event == Event::exceedance) {
    p_table_.resize(kPotentialNodes + 1);
    for (int i = 0; i <= kPotentialNodes; ++i) {
      p_table_[static_cast<std::size_t>(i)] =
          potential(p, x_lo_ + (x_hi_ - x_lo_) * i / kPotentialNodes);
    }
  }
  const std::size_t slab = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  v_.assign(slab * static_cast<std::size_t>(g.levels + 1), 0.0);
  std::vector<double> control(slab, 0.0);
  for (int k = g.levels; k >= 0; --k) fill_level(k, threads, control);
}

double CostToGo::potential_table(double x) const {
  if (x <= x_lo_ || x >= x_hi_) return potential(c_.p, x);
  const double f = (x - x_lo_) / (x_hi_ - x_lo_) * kPotentialNodes;
  const int i = std::min(static_cast<int>(f), kPotentialNodes - 1);
  const double t = f - i;
  const std::size_t s = static_cast<std::size_t>(i);
  return (1.0 - t) * p_table_[s] + t * p_table_[s + 1];
}

bool CostToGo::in_event(double x, double y) const {
  if (c_.event == Event::near_collision) return x < c_.r;
  return 0.5 * y * y + potential_table(x) > c_.h_exceed;
}

// The x nodes are x_lo + (x_hi - x_lo) s^2, s uniform in [0, 1]: dense near x_lo, where the
// brake beta/x^2 varies fastest.
double CostToGo::x_node(int i) const {
  const double s = static_cast<double>(i) / (g_.nx - 1);
  return x_lo_ + (x_hi_ - x_lo_) * s * s;
}

double CostToGo::interpolate(int k, double x, double y) const {
  const double fx =
      std::sqrt((std::clamp(x, x_lo_, x_hi_) - x_lo_) / (x_hi_ - x_lo_)) * (g_.nx - 1);
  const double fy = (std::clamp(y, -y_hi_, y_hi_) + y_hi_) / hy_;
  const int i = std::min(static_cast<int>(fx), g_.nx - 2);
  const int j = std::min(static_cast<int>(fy), g_.ny - 2);
  const double tx = fx - i, ty = fy - j;
  const double* v = v_.data() +
                    (static_cast<std::size_t>(k) * static_cast<std::size_t>(g_.nx) +
                     static_cast<std::size_t>(i)) *
                        static_cast<std::size_t>(g_.ny) +
                    j;
  const double* w = v + g_.ny;
  return (1.0 - tx) * ((1.0 - ty) * v[0] + ty * v[1]) + tx * ((1.0 - ty) * w[0] + ty * w[1]);
}

// V at node (i, j) of level k from level k + 1, and its control: the best of the coarse
// controls, the golden section between the neighbours of the best coarse one, and the control
// `warm` that was best at this node one level later. That last candidate makes V nondecreasing
// in t exactly, as the exact minimum is (less time left never costs less): by induction,
// V_k(z) <= J_{k+1}(warm) <= J_{k+2}(warm) = V_{k+1}(z), J_m(c) being the cost of c against
// level m.
CostToGo::Node CostToGo::node_value(int k, int i, int j, double warm) const {
  const Params<double>& p = c_.p;
  const double x = x_node(i), y = -y_hi_ + hy_ * j;
  if (in_event(x, y)) return {0.0, 0.0};
  if (k == g_.levels) return {kActionCap, 0.0};
  const double D = D_, qa = 1.0 + p.alpha * D;
  const double u_pre = y + p.alpha * x - p.beta / x - D * potential_prime(p, x);
  Node best{kActionCap, 0.0};
  auto cost = [&](double ctl) {
    const double un = u_pre + D * ctl;
    const double b = x + D * un;
    const double sq = std::sqrt(b * b + 4.0 * qa * p.beta * D);
    const double xn = b < 0 ? 2.0 * p.beta * D / (sq - b) : (b + sq) / (2.0 * qa);
    const double yn = un - p.alpha * xn + p.beta / xn;
    const double v = 0.5 * ctl * ctl * D + (in_event(xn, yn) ? 0.0 : interpolate(k + 1, xn, yn));
    if (v < best.value) best = {v, ctl};
    return v;
  };
  cost(warm);
  const double C = std::sqrt(2.0 * kActionCap / D);
  auto control = [&](int m) {
    const double s = static_cast<double>(m) / kControlSteps;
    return C * s * std::fabs(s);
  };
  int coarse = 0;
  double coarse_cost = cost(0.0);
  for (int m = -kControlSteps; m <= kControlSteps; ++m) {
    const double v = cost(control(m));
    if (v < coarse_cost) coarse_cost = v, coarse = m;
  }
  double a = control(std::max(coarse - 1, -kControlSteps));
  double b = control(std::min(coarse + 1, kControlSteps));
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int s = 0; s < kGoldenSteps; ++s) {
    const double l = b - phi * (b - a), r = a + phi * (b - a);
    const double fl = cost(l), fr = cost(r);
    (fl < fr ? b : a) = fl < fr ? r : l;
  }
  return best;
}

// Level k from level k + 1, node by node (independent tasks: the same bits for any thread
// count); `control` holds the best controls of level k + 1 and gets those of level k.
void CostToGo::fill_level(int k, int threads, std::vector<double>& control) {
  const std::size_t ny = static_cast<std::size_t>(g_.ny);
  const std::size_t base = static_cast<std::size_t>(k) * static_cast<std::size_t>(g_.nx) * ny;
  std::vector<double> next(control.size());
  parallel_for(g_.nx, threads, [&](int i) {
    for (int j = 0; j < g_.ny; ++j) {
      const std::size_t n = static_cast<std::size_t>(i) * ny + static_cast<std::size_t>(j);
      const Node v = node_value(k, i, j, control[n]);
      v_[base + n] = v.value;
      next[n] = v.control;
    }
  });
  control.swap(next);
}

double CostToGo::value(double t, double x, double y) const {
  if (in_event(x, y)) return 0.0;
  const double L = static_cast<double>(c_.steps) * c_.dt;
  const double f = std::max(t, 0.0) / D_;
  const int k = static_cast<int>(f);
  if (k >= g_.levels - 1) return interpolate(g_.levels - 1, x, y) * D_ / std::max(L - t, 0.01 * D_);
  const double s = f - k;
  return (1.0 - s) * interpolate(k, x, y) + s * interpolate(k + 1, x, y);
}

double CostToGo::at_start() const {
  return value(0.0, c_.p.x0, c_.p.y0);
}

}  // namespace ovm::ams
