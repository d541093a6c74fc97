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

ValueGrid::ValueGrid(const Config& c, const CostToGoGrid& g, double D)
    : c_(c), nx_(g.nx), ny_(g.ny), D_(D) {
  validate(c);
  if (g.nx < 2 || g.ny < 2 || g.levels < 2) throw BadInput("cost to go: a grid of >= 2 nodes");
  const Params<double>& p = c.p;
  const double xi = x_inf(p);
  if (c.event == Event::exceedance) {
    // The set H <= h_exceed: P >= 0 gives |y| <= sqrt(2 h); x runs from where P = h toward the
    // leader (or 2% of x_inf when P stays below h down to 0) to xbar.
    // Beyond x0 + y_hi L (or x_inf + y_hi L) no path goes by L at speeds below y_hi: xbar may
    // be far (P' small beyond x_inf as v0 nears 1 + tanh 2), and the grid stays where paths are.
    y_hi_ = std::sqrt(2.0 * c.h_exceed);
    x_lo_ = potential(p, 0.0) > c.h_exceed ? level_crossing(p, c.h_exceed, false) : 0.02 * xi;
    x_hi_ =
        std::min(level_crossing(p, c.h_exceed, true),
                 std::max(p.x0, xi) + y_hi_ * std::max(1.0, static_cast<double>(c.steps) * c.dt));
    p_table_.resize(kPotentialNodes + 1);
    for (int i = 0; i <= kPotentialNodes; ++i) {
      p_table_[static_cast<std::size_t>(i)] =
          potential(p, x_lo_ + (x_hi_ - x_lo_) * i / kPotentialNodes);
    }
  } else {
    // Paths that creep up to the leader keep |y| small (beta y/x^2 brakes them): |y| up to
    // |y0| + ybar, x from r to twice the larger of x0 and x_inf, in log x (the brake beta/x
    // changes by the same factor from node to node, however small r is).
    log_x_ = true;
    x_lo_ = c.r;
    x_hi_ = 2.0 * std::max(p.x0, xi);
    y_hi_ = std::fabs(p.y0) + std::sqrt(2.0 * (h0(p) + 1.0));
  }
  hy_ = 2.0 * y_hi_ / (ny_ - 1);
}

double ValueGrid::potential_table(double x) const {
  if (x <= x_lo_ || x >= x_hi_) return potential(c_.p, x);
  const double f = (x - x_lo_) / (x_hi_ - x_lo_) * kPotentialNodes;
  const int i = std::min(static_cast<int>(f), kPotentialNodes - 1);
  const double t = f - i;
  const std::size_t s = static_cast<std::size_t>(i);
  return (1.0 - t) * p_table_[s] + t * p_table_[s + 1];
}

bool ValueGrid::in_event(double x, double y) const {
  if (c_.event == Event::near_collision) return x < c_.r;
  return 0.5 * y * y + potential_table(x) > c_.h_exceed;
}

// The x nodes are x_lo (x_hi/x_lo)^s (near collision) or x_lo + (x_hi - x_lo) s^2
// (exceedance), s uniform in [0, 1]: dense near x_lo, where the brake beta/x^2 varies fastest.
double ValueGrid::x_node(int i) const {
  const double s = static_cast<double>(i) / (nx_ - 1);
  return log_x_ ? x_lo_ * std::pow(x_hi_ / x_lo_, s) : x_lo_ + (x_hi_ - x_lo_) * s * s;
}

// s of x_node, for x in [x_lo, x_hi].
double ValueGrid::x_coordinate(double x) const {
  return log_x_ ? std::log(x / x_lo_) / std::log(x_hi_ / x_lo_)
                : std::sqrt((x - x_lo_) / (x_hi_ - x_lo_));
}

double ValueGrid::interpolate(const double* slab, double x, double y) const {
  const double fx = x_coordinate(std::clamp(x, x_lo_, x_hi_)) * (nx_ - 1);
  const double fy = (std::clamp(y, -y_hi_, y_hi_) + y_hi_) / hy_;
  const int i = std::min(static_cast<int>(fx), nx_ - 2);
  const int j = std::min(static_cast<int>(fy), ny_ - 2);
  const double tx = fx - i, ty = fy - j;
  const double* v = slab + static_cast<std::size_t>(i) * static_cast<std::size_t>(ny_) +
                    static_cast<std::size_t>(j);
  const double* w = v + ny_;
  return (1.0 - tx) * ((1.0 - ty) * v[0] + ty * v[1]) + tx * ((1.0 - ty) * w[0] + ty * w[1]);
}

double ValueGrid::step_to(double x, double y, double ctl, double* yn) const {
  const Params<double>& p = c_.p;
  const double D = D_, qa = 1.0 + p.alpha * D;
  const double un = y + p.alpha * x - p.beta / x - D * potential_prime(p, x) + D * ctl;
  const double b = x + D * un;
  const double sq = std::sqrt(b * b + 4.0 * qa * p.beta * D);
  const double xn = b < 0 ? 2.0 * p.beta * D / (sq - b) : (b + sq) / (2.0 * qa);
  *yn = un - p.alpha * xn + p.beta / xn;
  return xn;
}

// The candidate `warm` (the best control of the same node one level later, when building V)
// makes V nondecreasing in t exactly, as the exact minimum is (less time left never costs less):
// by induction, V_k(z) <= J_{k+1}(warm) <= J_{k+2}(warm) = V_{k+1}(z), J_m(c) being the cost of
// c against level m.
ValueGrid::Best ValueGrid::best(const double* next, double x, double y, double warm) const {
  Best out{kActionCap, 0.0};
  auto cost = [&](double ctl) {
    double yn = 0;
    const double xn = step_to(x, y, ctl, &yn);
    const double v = 0.5 * ctl * ctl * D_ + (in_event(xn, yn) ? 0.0 : interpolate(next, xn, yn));
    if (v < out.value) out = {v, ctl};
    return v;
  };
  cost(warm);
  const double C = std::sqrt(2.0 * kActionCap / D_);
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
  return out;
}

// Node by node (independent tasks: the same bits for any thread count).
void ValueGrid::update(const double* next, double* out, std::vector<double>& control,
                       int threads) const {
  std::vector<double> warm(control);
  parallel_for(nx_, threads, [&](int i) {
    for (int j = 0; j < ny_; ++j) {
      const std::size_t n =
          static_cast<std::size_t>(i) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(j);
      const double x = x_node(i), y = -y_hi_ + hy_ * j;
      const Best b = in_event(x, y) ? Best{0.0, 0.0} : best(next, x, y, warm[n]);
      out[n] = b.value;
      control[n] = b.control;
    }
  });
}

std::vector<double> ValueGrid::terminal() const {
  std::vector<double> v(nodes());
  for (int i = 0; i < nx_; ++i) {
    for (int j = 0; j < ny_; ++j) {
      v[static_cast<std::size_t>(i) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(j)] =
          in_event(x_node(i), -y_hi_ + hy_ * j) ? 0.0 : kActionCap;
    }
  }
  return v;
}

CostToGo::CostToGo(const Config& c, int threads, const CostToGoGrid& g)
    : c_(c), levels_(g.levels), grid_(c, g, static_cast<double>(c.steps) * c.dt / g.levels) {
  const std::size_t n = grid_.nodes();
  v_.resize(n * static_cast<std::size_t>(levels_ + 1));
  const std::vector<double> last = grid_.terminal();
  std::copy(last.begin(), last.end(), v_.begin() + static_cast<std::ptrdiff_t>(n) * levels_);
  std::vector<double> control(n, 0.0);
  for (int k = levels_ - 1; k >= 0; --k) {
    grid_.update(slab(k + 1), v_.data() + static_cast<std::size_t>(k) * n, control, threads);
  }
}

double CostToGo::value(double t, double x, double y) const {
  const double D = grid_.D(), L = static_cast<double>(c_.steps) * c_.dt;
  const double f = std::max(t, 0.0) / D;
  const int k = static_cast<int>(f);
  if (k >= levels_ - 1) {
    return grid_.interpolate(slab(levels_ - 1), x, y) * D / std::max(L - t, 0.01 * D);
  }
  const double s = f - k;
  return (1.0 - s) * grid_.interpolate(slab(k), x, y) + s * grid_.interpolate(slab(k + 1), x, y);
}

// The levels' best controls followed from (x, y) at t = 0, one level a step.
CostToGo::Path CostToGo::optimal_path(double x, double y) const {
  Path out;
  double warm = 0;
  for (int k = 0; k <= levels_; ++k) {
    out.t.push_back(k * grid_.D());
    out.x.push_back(x);
    out.y.push_back(y);
    if (grid_.in_event(x, y)) {
      out.reached = true;
      break;
    }
    if (k == levels_) break;
    warm = grid_.best(slab(k + 1), x, y, warm).control;
    x = grid_.step_to(x, y, warm, &y);
  }
  return out;
}

double CostToGo::at_start() const {
  return value(0.0, c_.p.x0, c_.p.y0);
}

double CostToGo::cap() {
  return kActionCap;
}

bool CostToGo::at_cap(double v) {
  return v >= kActionCap * (1.0 - 1e-4);
}

bool CostToGo::serves(const Config& c) const {
  const Params<double>&p = c.p, &q = c_.p;
  const double L = static_cast<double>(c.steps) * c.dt, M = static_cast<double>(c_.steps) * c_.dt;
  return p.alpha == q.alpha && p.beta == q.beta && p.d == q.d && p.v0 == q.v0 &&
         c.event == c_.event && std::fabs(L - M) <= 1e-9 * M &&
         (c.event == Event::exceedance ? c.h_exceed == c_.h_exceed : c.r == c_.r);
}

QuasiPotential quasi_potential(const Config& c, int threads, double T, double D,
                               const CostToGoGrid& g) {
  const ValueGrid grid(c, g, D);
  const double xi = x_inf(c.p);
  std::vector<double> v = grid.terminal(), next(v.size()), control(v.size(), 0.0);
  QuasiPotential out;
  out.T = T;
  const int steps = static_cast<int>(std::lround(T / D)), tail = steps / 4;
  double at_tail = 0;
  for (int k = 1; k <= steps; ++k) {
    grid.update(v.data(), next.data(), control, threads);
    v.swap(next);
    if (k == steps - tail) at_tail = grid.interpolate(v.data(), xi, 0.0);
  }
  out.W = grid.interpolate(v.data(), xi, 0.0);
  out.tail_change = at_tail - out.W;
  return out;
}

}  // namespace ovm::ams
