#include "ovm/simulation/action.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>

#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/model.hpp"
#include "ovm/simulation/sde.hpp"

namespace ovm::ldp {

namespace {

// The discretised action on a uniform grid t_i = i h, h = T/M: x_0 = x0, the ghost
// x_{-1} = x_1 - 2 h y0 (so the central x'(0) is y0), residuals r_i = x''_i - B_2(x_i, x'_i)
// with central differences for i = 0 .. M-1, S = (h/2) sum r_i^2. Exceedance: x_1 .. x_M free
// and the penalty mu (c - H(x_M, y_M))_+^2 with the one-sided y_M = (3 x_M - 4 x_{M-1} +
// x_{M-2})/(2h); near collision: x_M = r, x_1 .. x_{M-1} free.
class Action {
 public:
  Action(const ams::Config& c, double T, int M) : c_(c), M_(M), h_(T / M) {}
  bool exceedance() const { return c_.event == ams::Event::exceedance; }
  int size() const { return exceedance() ? M_ : M_ - 1; }

  std::vector<double> full(const std::vector<double>& v) const {
    std::vector<double> x(static_cast<std::size_t>(M_ + 1));
    x[0] = c_.p.x0;
    for (int i = 1; i <= size(); ++i)
      x[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i - 1)];
    if (!exceedance()) x[static_cast<std::size_t>(M_)] = c_.r;
    return x;
  }
  double y_end(const std::vector<double>& x) const {
    const std::size_t M = static_cast<std::size_t>(M_);
    return (3 * x[M] - 4 * x[M - 1] + x[M - 2]) / (2 * h_);
  }

  // S (without the penalty) and, with the penalty mu, the objective and its gradient.
  double value(const std::vector<double>& v, double mu, std::vector<double>* grad,
               double* action) const {
    const std::vector<double> x = full(v);
    std::vector<double> gx(x.size(), 0.0);
    const std::optional<double> S = sum_of_squares(x, gx);
    if (!S) return std::numeric_limits<double>::infinity();
    double obj = *S;
    if (exceedance()) add_end_penalty(x, mu, obj, gx);
    if (grad) {
      grad->assign(static_cast<std::size_t>(size()), 0.0);
      for (int i = 1; i <= size(); ++i)
        (*grad)[static_cast<std::size_t>(i - 1)] = gx[static_cast<std::size_t>(i)];
    }
    if (action) *action = *S;
    return obj;
  }

  double h() const { return h_; }

 private:
  // S = (h/2) sum r_i^2, its gradient in x added to gx; none where some x_i <= 0.
  std::optional<double> sum_of_squares(const std::vector<double>& x,
                                       std::vector<double>& gx) const {
    const Params<double>& p = c_.p;
    double S = 0;
    const double h2 = h_ * h_;
    for (int i = 0; i < M_; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const double xm = i == 0 ? x[1] - 2 * h_ * p.y0 : x[k - 1];
      const double xdd = (x[k + 1] - 2 * x[k] + xm) / h2;
      const double xd = i == 0 ? p.y0 : (x[k + 1] - x[k - 1]) / (2 * h_);
      if (!(x[k] > 0)) return std::nullopt;
      // B_2 and its partial derivatives from the model template, with first-order jets.
      const Jet<double> bx = B(p, Jet<double>::variable(x[k], 1), Jet<double>(xd))[1];
      const Jet<double> by = B(p, Jet<double>(x[k]), Jet<double>::variable(xd, 1))[1];
      const double r = xdd - bx[0];
      S += 0.5 * h_ * r * r;
      const double w = h_ * r;
      // d r / d x_j
      if (i == 0) {
        gx[1] += w * 2 / h2;
        gx[0] += w * (-2 / h2 - bx[1]);
      } else {
        gx[k + 1] += w * (1 / h2 - by[1] / (2 * h_));
        gx[k] += w * (-2 / h2 - bx[1]);
        gx[k - 1] += w * (1 / h2 + by[1] / (2 * h_));
      }
    }
    return S;
  }

  // Exceedance: the penalty mu (c - H(x_M, y_M))_+^2 added to obj, its gradient to gx.
  void add_end_penalty(const std::vector<double>& x, double mu, double& obj,
                       std::vector<double>& gx) const {
    const Params<double>& p = c_.p;
    const std::size_t M = static_cast<std::size_t>(M_);
    const double ye = y_end(x);
    const double gap = c_.h_exceed - H(p, x[M], ye);
    if (!(gap > 0)) return;
    obj += mu * gap * gap;
    const double pp = potential_prime(p, x[M]);
    const double f = -2 * mu * gap;
    gx[M] += f * (pp + ye * 3 / (2 * h_));
    gx[M - 1] += f * ye * (-4 / (2 * h_));
    gx[M - 2] += f * ye * (1 / (2 * h_));
  }

  const ams::Config& c_;
  int M_;
  double h_;
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

using Pairs = std::deque<std::vector<double>>;

// The L-BFGS direction d = -H g by the two-loop recursion over the pairs (S, Y) (without any:
// the gradient scaled to length 1e-3).
std::vector<double> lbfgs_direction(const Pairs& S, const Pairs& Y, const std::vector<double>& g) {
  std::vector<double> q = g;
  std::vector<double> al(S.size());
  for (std::size_t j = S.size(); j-- > 0;) {
    al[j] = dot(S[j], q) / dot(Y[j], S[j]);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] -= al[j] * Y[j][i];
  }
  if (!S.empty()) {
    const double gamma = dot(S.back(), Y.back()) / dot(Y.back(), Y.back());
    for (double& e : q) e *= gamma;
  } else {
    const double n = std::sqrt(dot(g, g));
    for (double& e : q) e *= 1e-3 / n;
  }
  for (std::size_t j = 0; j < S.size(); ++j) {
    const double b = dot(Y[j], q) / dot(Y[j], S[j]);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] += (al[j] - b) * S[j][i];
  }
  for (double& e : q) e = -e;
  return q;
}

// Backtracking (Armijo) along q from v, the step halved up to 60 times: the point vn, its
// gradient gn; returns the value there.
double line_search(const Action& A, double mu, const std::vector<double>& v, double f,
                   const std::vector<double>& q, double slope, std::vector<double>& vn,
                   std::vector<double>& gn) {
  double step = 1;
  double fn = 0;
  for (int ls = 0; ls < 60; ++ls, step *= 0.5) {
    vn = v;
    for (std::size_t i = 0; i < v.size(); ++i) vn[i] += step * q[i];
    fn = A.value(vn, mu, &gn, nullptr);
    if (fn <= f + 1e-4 * step * slope) break;
  }
  return fn;
}

// Keeps the pair (vn - v, gn - g) where its curvature is positive, the last 12 pairs only.
void remember(Pairs& S, Pairs& Y, const std::vector<double>& v, const std::vector<double>& vn,
              const std::vector<double>& g, const std::vector<double>& gn) {
  std::vector<double> s(v.size()), y(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) s[i] = vn[i] - v[i], y[i] = gn[i] - g[i];
  if (dot(s, y) > 1e-16) {
    S.push_back(s);
    Y.push_back(y);
    if (S.size() > 12) S.pop_front(), Y.pop_front();
  }
}

// L-BFGS with a backtracking (Armijo) line search; returns the iterations used.
int lbfgs(const Action& A, std::vector<double>& v, double mu, int max_iter) {
  std::vector<double> g, gn, vn;
  double f = A.value(v, mu, &g, nullptr);
  Pairs S, Y;
  int it = 0;
  for (; it < max_iter; ++it) {
    if (std::sqrt(dot(g, g)) < 1e-9) break;
    std::vector<double> q = lbfgs_direction(S, Y, g);
    double slope = dot(g, q);
    if (!(slope < 0)) {  // not a descent direction: restart from the gradient
      S.clear();
      Y.clear();
      q = g;
      const double n = std::sqrt(dot(g, g));
      for (double& e : q) e *= -1e-3 / n;
      slope = dot(g, q);
    }
    const double fn = line_search(A, mu, v, f, q, slope, vn, gn);
    if (!(fn <= f)) break;
    remember(S, Y, v, vn, g, gn);
    const bool tiny = std::fabs(f - fn) < 1e-14 * (1 + std::fabs(f));
    v = vn;
    g = gn;
    f = fn;
    if (tiny) break;
  }
  return it;
}

// The start of the minimisation: the noise-free path (the scheme of sde.hpp with eps = 0),
// bent to the target; the free nodes.
std::vector<double> start_path(const ams::Config& c, const Action& A, int nodes) {
  std::vector<double> xs(static_cast<std::size_t>(nodes + 1));
  double x = c.p.x0, u = sde::U_of(c.p, c.p.x0, c.p.y0);
  const double h = A.h();
  const double qa = 1 + c.p.alpha * h;
  xs[0] = x;
  for (int i = 1; i <= nodes; ++i) {
    u -= h * potential_prime(c.p, x);
    const double b = x + h * u, s = std::sqrt(b * b + 4 * qa * c.p.beta * h);
    x = b >= 0 ? (b + s) / (2 * qa) : 2 * c.p.beta * h / (s - b);
    xs[static_cast<std::size_t>(i)] = x;
  }
  std::vector<double> v(static_cast<std::size_t>(A.size()));
  const double end_shift = A.exceedance() ? 0.0 : c.r - xs.back();
  for (int i = 1; i <= A.size(); ++i) {
    const double s = static_cast<double>(i) / nodes;
    v[static_cast<std::size_t>(i - 1)] = xs[static_cast<std::size_t>(i)] + end_shift * s * s;
  }
  return v;
}

// The path of the free nodes v: t, x and y on the grid, and the end's violation.
void set_path(const ams::Config& c, const Action& A, const std::vector<double>& v, int nodes,
              ActionResult& out) {
  const std::vector<double> x = A.full(v);
  out.t.clear();
  out.x = x;
  out.y.clear();
  for (int i = 0; i <= nodes; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    out.t.push_back(i * A.h());
    out.y.push_back(i == 0       ? c.p.y0
                    : i == nodes ? A.y_end(x)
                                 : (x[k + 1] - x[k - 1]) / (2 * A.h()));
  }
  out.violation = A.exceedance() ? c.h_exceed - H(c.p, x.back(), A.y_end(x)) : 0.0;
}

}  // namespace

ActionResult minimum_action(const ams::Config& c, int nodes) {
  const double L = static_cast<double>(c.steps) * c.dt;
  ActionResult best;
  best.action = std::numeric_limits<double>::infinity();
  for (double frac : {0.25, 0.5, 0.75, 1.0}) {
    const double T = frac * L;
    const Action A(c, T, nodes);
    std::vector<double> v = start_path(c, A, nodes);
    int its = 0;
    for (double mu : {1e2, 1e4, 1e6}) {
      its += lbfgs(A, v, mu, 2000);
      if (!A.exceedance()) break;
    }
    double S = 0;
    A.value(v, 1e6, nullptr, &S);
    if (S < best.action) {
      best.action = S;
      best.T = T;
      best.iterations = its;
      set_path(c, A, v, nodes, best);
    }
  }
  return best;
}

}  // namespace ovm::ldp
