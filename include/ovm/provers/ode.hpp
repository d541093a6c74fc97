// A validated Taylor-series integrator for autonomous ODEs u' = F(u) in R^N.
//
// * Taylor coefficients by automatic differentiation: the model's own templated vector field
//   is evaluated once on a recording scalar (Tape::Var), which gives the expression DAG of F;
//   the DAG is then replayed coefficient by coefficient with the recurrences of jet.hpp
//   (O(order^2) per step instead of one jet evaluation per order). Replays run on intervals,
//   and on Grad<N> (interval value + interval gradient) for the Jacobian of the Taylor map.
// * A-priori enclosure Y of the solution over the whole step by the high-order inclusion test
//   sum_{k<=n} c_k([x]) [0,h]^k + c_{n+1}(Y) [0,h]^{n+1} subset int Y (Corliss and Rihm;
//   Nedialkov and Jackson), with epsilon inflation, the step halved when the test fails.
// * Lohner's method against the wrapping effect, in the doubleton form x_hat + C r0 + B r:
//   r0 is the initial box (minus its centre) and C the propagated linear part; the local
//   errors live in B r with B orthogonal (QR of the propagated matrix, columns sorted by the
//   length they carry). B^-1 is enclosed rigorously. The Taylor increment sum_{k>=1} c_k h^k
//   (c_k at the point x_hat) plus the remainder is kept apart from x_hat, so that no step
//   rounds at the magnitude of the state (issue 8: 3.6e-16 on the barrier ODE, 2.2e-15 on the
//   flow from (1, -1) at t = 20, against 1.25e-15 and 6.7e-15 with the Taylor map summed whole).
// * Box initial values; adaptive step from the Taylor coefficients; order from the tolerance
//   unless set; components that must stay positive (the car-following model's x > 0): a step
//   whose enclosure reaches 0 there is rejected and retried smaller.
// * Never aborts: a failure is a Result with ok = false and a diagnostic (where, state, why).
//
// Non-autonomous problems: append t as a state with t' = 1.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cfenv>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/interval_eigen.hpp"

namespace ovm::ode {

template <int N>
using Box = std::array<Interval, N>;

// ---------------------------------------------------------------------------------------
// The arithmetic of the Taylor replay. The recurrences dominate the cost, so they run on
// UpInterval: a closed interval stored as (-lo, hi), every operation computed with the FPU
// in upward rounding (set once per replay by UpwardRounding), so that both ends round
// outward without switching modes per operation. Elementary functions at order 0 go through
// the rigorous ovm::Interval versions (MPFR) in round-to-nearest. Operands with an infinite
// end take the ovm::Interval path (no NaN from 0 * inf can be hidden by max).
class UpwardRounding {
 public:
  UpwardRounding() : old_(std::fegetround()) { std::fesetround(FE_UPWARD); }
  ~UpwardRounding() { std::fesetround(old_); }
  UpwardRounding(const UpwardRounding&) = delete;
  UpwardRounding& operator=(const UpwardRounding&) = delete;

 private:
  int old_;
};

class UpInterval {
 public:
  UpInterval() : nlo_(0.0), hi_(0.0) {}
  UpInterval(double x) : nlo_(-x), hi_(x) {}                     // NOLINT: a point
  UpInterval(const Interval& x) : nlo_(-x.lo()), hi_(x.hi()) {}  // NOLINT: exact
  static UpInterval raw(double nlo, double hi) {
    UpInterval r;
    r.nlo_ = nlo;
    r.hi_ = hi;
    return r;
  }
  Interval interval() const { return Interval(-nlo_, hi_); }  // throws on NaN
  double nlo() const { return nlo_; }
  double hi() const { return hi_; }
  bool finite() const { return std::isfinite(nlo_) && std::isfinite(hi_); }

 private:
  double nlo_, hi_;
};

// Leaves upward rounding for an ovm::Interval operation and returns to it.
template <class Fn>
UpInterval via_interval(Fn&& fn) {
  std::fesetround(FE_TONEAREST);
  struct Back {
    ~Back() { std::fesetround(FE_UPWARD); }
  } back;
  return UpInterval(fn());
}

inline UpInterval operator+(const UpInterval& a, const UpInterval& b) {
  return UpInterval::raw(a.nlo() + b.nlo(), a.hi() + b.hi());
}
inline UpInterval operator-(const UpInterval& a, const UpInterval& b) {
  return UpInterval::raw(a.nlo() + b.hi(), a.hi() + b.nlo());
}
inline UpInterval operator-(const UpInterval& a) {
  return UpInterval::raw(a.hi(), a.nlo());
}
inline UpInterval operator*(const UpInterval& a, const UpInterval& b) {
  if (!a.finite() || !b.finite()) return via_interval([&] { return a.interval() * b.interval(); });
  const double al = -a.nlo(), ah = a.hi(), bl = -b.nlo(), bh = b.hi();
  // hi = max x y rounded up; -lo = max (-x) y rounded up, over the corners.
  const double hi = std::fmax(std::fmax(al * bl, al * bh), std::fmax(ah * bl, ah * bh));
  const double nlo =
      std::fmax(std::fmax(a.nlo() * bl, a.nlo() * bh), std::fmax((-ah) * bl, (-ah) * bh));
  return UpInterval::raw(nlo, hi);
}
inline UpInterval operator/(const UpInterval& a, const UpInterval& b) {
  const double bl = -b.nlo(), bh = b.hi();
  if (!a.finite() || !b.finite() || (bl <= 0 && 0 <= bh)) {
    return via_interval([&] { return a.interval() / b.interval(); });  // throws on 0 in b
  }
  const double al = -a.nlo(), ah = a.hi();
  const double hi = std::fmax(std::fmax(al / bl, al / bh), std::fmax(ah / bl, ah / bh));
  const double nlo =
      std::fmax(std::fmax(a.nlo() / bl, a.nlo() / bh), std::fmax((-ah) / bl, (-ah) / bh));
  return UpInterval::raw(nlo, hi);
}
inline UpInterval sqr(const UpInterval& a) {
  if (!a.finite()) return via_interval([&] { return sqr(a.interval()); });
  const double l = -a.nlo(), h = a.hi();
  if (l >= 0) return UpInterval::raw(a.nlo() * l, h * h);  // [l^2, h^2]
  if (h <= 0) return UpInterval::raw((-h) * h, l * l);     // [h^2, l^2]
  return UpInterval::raw(0.0, std::fmax(l * l, h * h));
}
inline UpInterval sqrt(const UpInterval& a) {
  return via_interval([&] { return sqrt(a.interval()); });
}
inline UpInterval exp(const UpInterval& a) {
  return via_interval([&] { return exp(a.interval()); });
}
inline UpInterval log(const UpInterval& a) {
  return via_interval([&] { return log(a.interval()); });
}
inline UpInterval tanh(const UpInterval& a) {
  return via_interval([&] { return tanh(a.interval()); });
}
inline UpInterval log_cosh(const UpInterval& a) {
  return via_interval([&] { return log_cosh(a.interval()); });
}
inline UpInterval atanh(const UpInterval& a) {
  return via_interval([&] { return atanh(a.interval()); });
}

// Forward-mode derivative in N directions: value and gradient.
template <int N>
struct Grad {
  UpInterval v;
  std::array<UpInterval, N> d{};
  Grad() = default;
  Grad(const UpInterval& value) : v(value) {}  // NOLINT: a constant
  Grad(double value) : v(value) {}             // NOLINT: a constant
};
template <int N>
Grad<N> operator+(const Grad<N>& a, const Grad<N>& b) {
  Grad<N> r(a.v + b.v);
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] + b.d[j];
  return r;
}
template <int N>
Grad<N> operator-(const Grad<N>& a, const Grad<N>& b) {
  Grad<N> r(a.v - b.v);
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] - b.d[j];
  return r;
}
template <int N>
Grad<N> operator-(const Grad<N>& a) {
  Grad<N> r(-a.v);
  for (int j = 0; j < N; ++j) r.d[j] = -a.d[j];
  return r;
}
template <int N>
Grad<N> operator*(const Grad<N>& a, const Grad<N>& b) {
  Grad<N> r(a.v * b.v);
  for (int j = 0; j < N; ++j) r.d[j] = a.v * b.d[j] + a.d[j] * b.v;
  return r;
}
template <int N>
Grad<N> operator*(const Grad<N>& a, const UpInterval& s) {
  Grad<N> r(a.v * s);
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] * s;
  return r;
}
template <int N>
Grad<N> operator/(const Grad<N>& a, const Grad<N>& b) {
  Grad<N> r(a.v / b.v);
  for (int j = 0; j < N; ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) / b.v;
  return r;
}
template <int N>
Grad<N> operator*(const UpInterval& s, const Grad<N>& a) {
  return a * s;
}
template <int N>
Grad<N> operator/(const Grad<N>& a, const UpInterval& s) {
  Grad<N> r(a.v / s);
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] / s;
  return r;
}
// The chain rule for a function with value fv and derivative df at a.v.
template <int N>
Grad<N> chain(const Grad<N>& a, const UpInterval& fv, const UpInterval& df) {
  Grad<N> r(fv);
  for (int j = 0; j < N; ++j) r.d[j] = df * a.d[j];
  return r;
}
template <int N>
Grad<N> sqr(const Grad<N>& a) {
  return chain(a, sqr(a.v), UpInterval(2.0) * a.v);
}
template <int N>
Grad<N> sqrt(const Grad<N>& a) {
  const UpInterval s = sqrt(a.v);
  return chain(a, s, UpInterval(1.0) / (UpInterval(2.0) * s));
}
template <int N>
Grad<N> exp(const Grad<N>& a) {
  const UpInterval e = exp(a.v);
  return chain(a, e, e);
}
template <int N>
Grad<N> log(const Grad<N>& a) {
  return chain(a, log(a.v), UpInterval(1.0) / a.v);
}
template <int N>
Grad<N> tanh(const Grad<N>& a) {
  const UpInterval t = tanh(a.v);
  return chain(a, t, UpInterval(1.0) - sqr(t));
}
template <int N>
Grad<N> log_cosh(const Grad<N>& a) {
  return chain(a, log_cosh(a.v), tanh(a.v));
}
template <int N>
Grad<N> atanh(const Grad<N>& a) {
  return chain(a, atanh(a.v), UpInterval(1.0) / (UpInterval(1.0) - sqr(a.v)));
}

// ---------------------------------------------------------------------------------------
// The expression DAG of one evaluation of a vector field, and its Taylor replay.
class Tape {
 public:
  enum class Op {
    input,
    constant,
    add,
    sub,
    mul,
    div,
    neg,
    sqr,
    sqrt,
    exp,
    log,
    tanh,
    tanh_aux,
    log_cosh,
    atanh
  };
  struct Node {
    Op op;
    int a = -1, b = -1;  // operands (tanh: b is its auxiliary 1 - tanh^2 node)
    Interval value;      // constants only
    bool is_const = false;
  };

  // The recording scalar: every operation appends a node (constants are folded).
  class Var {
   public:
    Var(Tape* t, int id) : tape_(t), id_(id) {}
    Tape* tape() const { return tape_; }
    int id() const { return id_; }

   private:
    Tape* tape_;
    int id_;
  };

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<int>& outputs() const { return outputs_; }
  int dim() const { return dim_; }

  // Records F on the N inputs.
  template <int N, class F>
  static Tape record(F&& field) {
    Tape t;
    t.dim_ = N;
    std::array<Var, N> u = make_inputs<N>(&t, std::make_integer_sequence<int, N>{});
    const auto out = field(u);
    static_assert(std::tuple_size_v<std::decay_t<decltype(out)>> == N,
                  "the vector field must return N components");
    for (const auto& o : out) t.outputs_.push_back(t.lift(o));
    return t;
  }

  int add_node(Op op, int a, int b = -1) {
    Node n;
    n.op = op;
    n.a = a;
    n.b = b;
    nodes_.push_back(n);
    return static_cast<int>(nodes_.size()) - 1;
  }
  int add_constant(const Interval& c) {
    Node n;
    n.op = Op::constant;
    n.value = c;
    n.is_const = true;
    nodes_.push_back(n);
    return static_cast<int>(nodes_.size()) - 1;
  }
  void set_aux(int node, int aux) { nodes_[node].b = aux; }
  bool is_const(int i) const { return nodes_[i].is_const; }
  const Interval& value(int i) const { return nodes_[i].value; }

  // Coefficient k of every non-input node, given coefficients 0..k of the inputs and 0..k-1
  // of everything. c is node-major with the given stride (at least k + 1). T is UpInterval or
  // Grad<N>; the caller holds UpwardRounding.
  template <class T>
  void coefficient(std::vector<T>& c, int stride, int k) const;

 private:
  // sum_{i=lo}^{hi} a_i b_{k-i}
  template <class T>
  static T convolution(const T* a, const T* b, int lo, int hi, int k) {
    T s(0.0);
    for (int i = lo; i <= hi; ++i) s = s + a[i] * b[k - i];
    return s;
  }
  // (1/k) sum_{i=1}^k i a_i q_{k-i}: the coefficient k of g with g' = a' q.
  template <class T>
  static T integral(const T* a, const T* q, int k) {
    T s(0.0);
    for (int i = 1; i <= k; ++i) s = s + (a[i] * q[k - i]) * UpInterval(static_cast<double>(i));
    return s / UpInterval(static_cast<double>(k));
  }
  // Coefficient k of one node n with operand coefficients a, b into r[k], by kind of operation.
  template <class T>
  void arithmetic_coefficient(const Node& n, const T* a, const T* b, T* r, int k) const;
  template <class T>
  static void power_coefficient(Op op, const T* a, T* r, int k);
  template <class T>
  static void transcendental_coefficient(Op op, const T* a, const T* b, T* r, int k);
  template <int N, int... I>
  static std::array<Var, N> make_inputs(Tape* t, std::integer_sequence<int, I...>) {
    return {((void)I, Var(t, t->add_node(Op::input, I)))...};
  }
  int lift(const Var& v) { return v.id(); }
  int lift(const Interval& c) { return add_constant(c); }
  int lift(double c) { return add_constant(Interval(c)); }

  std::vector<Node> nodes_;
  std::vector<int> outputs_;
  int dim_ = 0;
};

using Var = Tape::Var;

namespace tape_detail {
inline Var binary(Tape::Op op, const Var& a, const Var& b) {
  Tape* t = a.tape();
  if (t->is_const(a.id()) && t->is_const(b.id())) {
    const Interval x = t->value(a.id()), y = t->value(b.id());
    switch (op) {
      case Tape::Op::add:
        return Var(t, t->add_constant(x + y));
      case Tape::Op::sub:
        return Var(t, t->add_constant(x - y));
      case Tape::Op::mul:
        return Var(t, t->add_constant(x * y));
      default:
        return Var(t, t->add_constant(x / y));
    }
  }
  return Var(t, t->add_node(op, a.id(), b.id()));
}
inline Var constant(const Var& like, const Interval& c) {
  return Var(like.tape(), like.tape()->add_constant(c));
}
template <class Fn>
Var unary(Tape::Op op, const Var& a, Fn&& fold) {
  Tape* t = a.tape();
  if (t->is_const(a.id())) return Var(t, t->add_constant(fold(t->value(a.id()))));
  return Var(t, t->add_node(op, a.id()));
}
}  // namespace tape_detail

// A constant of the recorded field (e.g. a parameter the field needs in Var form).
inline Var constant(const Var& like, const Interval& c) {
  return tape_detail::constant(like, c);
}

inline Var operator+(const Var& a, const Var& b) {
  return tape_detail::binary(Tape::Op::add, a, b);
}
inline Var operator-(const Var& a, const Var& b) {
  return tape_detail::binary(Tape::Op::sub, a, b);
}
inline Var operator*(const Var& a, const Var& b) {
  return tape_detail::binary(Tape::Op::mul, a, b);
}
inline Var operator/(const Var& a, const Var& b) {
  return tape_detail::binary(Tape::Op::div, a, b);
}
inline Var operator-(const Var& a) {
  return tape_detail::unary(Tape::Op::neg, a, [](const Interval& x) { return -x; });
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator+(const Var& a, const C& c) {
  return a + tape_detail::constant(a, Interval(c));
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator+(const C& c, const Var& a) {
  return tape_detail::constant(a, Interval(c)) + a;
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator-(const Var& a, const C& c) {
  return a - tape_detail::constant(a, Interval(c));
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator-(const C& c, const Var& a) {
  return tape_detail::constant(a, Interval(c)) - a;
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator*(const Var& a, const C& c) {
  return a * tape_detail::constant(a, Interval(c));
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator*(const C& c, const Var& a) {
  return tape_detail::constant(a, Interval(c)) * a;
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator/(const Var& a, const C& c) {
  return a / tape_detail::constant(a, Interval(c));
}
template <class C>
requires std::is_constructible_v<Interval, C> Var operator/(const C& c, const Var& a) {
  return tape_detail::constant(a, Interval(c)) / a;
}

inline Var sqr(const Var& a) {
  return tape_detail::unary(Tape::Op::sqr, a, [](const Interval& x) { return sqr(x); });
}
inline Var sqrt(const Var& a) {
  return tape_detail::unary(Tape::Op::sqrt, a, [](const Interval& x) { return sqrt(x); });
}
inline Var exp(const Var& a) {
  return tape_detail::unary(Tape::Op::exp, a, [](const Interval& x) { return exp(x); });
}
inline Var log(const Var& a) {
  return tape_detail::unary(Tape::Op::log, a, [](const Interval& x) { return log(x); });
}
inline Var tanh(const Var& a) {
  Tape* t = a.tape();
  if (t->is_const(a.id())) return Var(t, t->add_constant(tanh(t->value(a.id()))));
  const int th = t->add_node(Tape::Op::tanh, a.id());
  const int aux = t->add_node(Tape::Op::tanh_aux, th);
  t->set_aux(th, aux);
  return Var(t, th);
}
inline Var log_cosh(const Var& a) {
  Tape* t = a.tape();
  if (t->is_const(a.id())) return Var(t, t->add_constant(log_cosh(t->value(a.id()))));
  const Var th = tanh(a);
  return Var(t, t->add_node(Tape::Op::log_cosh, a.id(), th.id()));
}
inline Var atanh(const Var& a) {
  Tape* t = a.tape();
  if (t->is_const(a.id())) return Var(t, t->add_constant(atanh(t->value(a.id()))));
  const Var q = 1.0 / (1.0 - sqr(a));
  return Var(t, t->add_node(Tape::Op::atanh, a.id(), q.id()));
}

template <class T>
void Tape::coefficient(std::vector<T>& c, int stride, int k) const {
  auto C = [&](int node) { return c.data() + static_cast<std::size_t>(node) * stride; };
  for (std::size_t idx = 0; idx < nodes_.size(); ++idx) {
    const Node& n = nodes_[idx];
    T* r = C(static_cast<int>(idx));
    if (n.op == Op::input) continue;
    if (n.op == Op::constant) {
      r[k] = k == 0 ? T(n.value) : T(0.0);
      continue;
    }
    const T* a = C(n.a);
    const T* b = n.b >= 0 ? C(n.b) : nullptr;
    switch (n.op) {
      case Op::add:
      case Op::sub:
      case Op::mul:
      case Op::div:
      case Op::neg:
        arithmetic_coefficient(n, a, b, r, k);
        break;
      case Op::sqr:
      case Op::sqrt:
        power_coefficient(n.op, a, r, k);
        break;
      default:
        transcendental_coefficient(n.op, a, b, r, k);
        break;
    }
  }
}

// add, sub, mul, div, neg; a product or quotient by a constant needs no convolution.
template <class T>
void Tape::arithmetic_coefficient(const Node& n, const T* a, const T* b, T* r, int k) const {
  switch (n.op) {
    case Op::add:
      r[k] = (k > 0 && is_const(n.a)) ? b[k] : (k > 0 && is_const(n.b)) ? a[k] : a[k] + b[k];
      break;
    case Op::sub:
      r[k] = (k > 0 && is_const(n.a)) ? -b[k] : (k > 0 && is_const(n.b)) ? a[k] : a[k] - b[k];
      break;
    case Op::mul:
      if (is_const(n.a)) {
        r[k] = b[k] * UpInterval(nodes_[n.a].value);
      } else if (is_const(n.b)) {
        r[k] = a[k] * UpInterval(nodes_[n.b].value);
      } else {
        r[k] = convolution(a, b, 0, k, k);
      }
      break;
    case Op::div:
      if (is_const(n.b)) {
        r[k] = a[k] / UpInterval(nodes_[n.b].value);
      } else {
        const T num = (k > 0 && is_const(n.a)) ? T(0.0) : a[k];
        r[k] = (num - convolution(b, r, 1, k, k)) / b[0];
      }
      break;
    case Op::neg:
      r[k] = -a[k];
      break;
    default:
      break;
  }
}

// sqr (the symmetric half of the convolution, doubled) and sqrt (r^2 = a solved for r_k).
template <class T>
void Tape::power_coefficient(Op op, const T* a, T* r, int k) {
  if (op == Op::sqrt) {
    r[k] = k == 0 ? sqrt(a[0]) : (a[k] - convolution(r, r, 1, k - 1, k)) / (UpInterval(2.0) * r[0]);
    return;
  }
  if (k == 0) {
    r[0] = sqr(a[0]);
    return;
  }
  T s(0.0);
  for (int i = 0; 2 * i < k; ++i) s = s + a[i] * a[k - i];
  s = s * UpInterval(2.0);
  if (k % 2 == 0) s = s + sqr(a[k / 2]);
  r[k] = s;
}

// exp, log, tanh (with its auxiliary 1 - tanh^2), log_cosh, atanh: g' = a' q integrated.
template <class T>
void Tape::transcendental_coefficient(Op op, const T* a, const T* b, T* r, int k) {
  switch (op) {
    case Op::exp:
      r[k] = k == 0 ? exp(a[0]) : integral(a, r, k);
      break;
    case Op::log:
      if (k == 0) {
        r[0] = log(a[0]);
      } else {
        T s(0.0);
        for (int i = 1; i < k; ++i) s = s + (r[i] * a[k - i]) * UpInterval(static_cast<double>(i));
        r[k] = (a[k] - s / UpInterval(static_cast<double>(k))) / a[0];
      }
      break;
    case Op::tanh:
      r[k] = k == 0 ? tanh(a[0]) : integral(a, b, k);
      break;
    case Op::tanh_aux:  // 1 - tanh^2, from the tanh node a (already at order k)
      r[k] = k == 0 ? T(1.0) - sqr(a[0]) : -convolution(a, a, 0, k, k);
      break;
    case Op::log_cosh:
      r[k] = k == 0 ? log_cosh(a[0]) : integral(a, b, k);
      break;
    case Op::atanh:
      r[k] = k == 0 ? atanh(a[0]) : integral(a, b, k);
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------------------------------
struct Options {
  int order = 0;            // Taylor order n; 0: chosen from tol (about -ln(tol)/2 + 2)
  double tol = 1e-17;       // local error target per step, relative to max(1, |x|)
  double width_tol = 1e-6;  // ... or relative to the width of the set, whichever is larger
  double h_min = 1e-10;     // give up (with a diagnostic) below this step
  double h_max = std::numeric_limits<double>::infinity();
  long max_steps = 1000000;
  std::vector<int> positive;       // components whose enclosure must stay > 0 (state space x > 0)
  std::vector<std::string> names;  // component names for diagnostics ("x", "y")

  int effective_order() const {
    if (order > 0) return std::min(order, 60);
    return std::clamp(static_cast<int>(std::ceil(-std::log(tol) / 2.0)) + 2, 6, 40);
  }
};

template <int N>
struct Step {
  Interval t;        // [t_start, t_end] of the step
  Box<N> enclosure;  // the solution over the whole step
  Box<N> end;        // the solution at t_end
  int order = 0;
};

template <int N>
struct Result {
  bool ok = false;
  std::string diagnostic;  // empty when ok
  std::vector<Step<N>> steps;
  double t_reached = 0.0;
  Box<N> end;            // enclosure at t_reached
  bool stopped = false;  // ok, and the caller's stop test ended the run before t1
  double max_end_width() const {
    double w = 0;
    for (const Interval& x : end) w = std::fmax(w, x.width());
    return w;
  }
};

template <int N>
std::string format_box(const Box<N>& b, const std::vector<std::string>& names = {}) {
  std::ostringstream s;
  s.precision(17);
  s << "(";
  for (int i = 0; i < N; ++i) {
    if (i) s << ", ";
    if (static_cast<int>(names.size()) > i) s << names[i] << " in ";
    s << "[" << b[i].lo() << ", " << b[i].hi() << "]";
  }
  s << ")";
  return s.str();
}

// The validated integrator for u' = F(u), F given once as a generic callable
// `[&](const auto& u) { return std::array{...}; }` over the model's templates.
template <int N>
class Integrator {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using IMat = IMatrix<N, N>;

  template <class F>
  explicit Integrator(F&& field, Options options = {})
      : tape_(Tape::record<N>(field)), opt_(std::move(options)) {}

  const Options& options() const { return opt_; }
  const Tape& tape() const { return tape_; }

  // Taylor coefficients c_0..c_n of the solution through the box x: c[k][i] encloses
  // u_i^(k)(t0)/k! for every solution with u(t0) in x.
  std::vector<Box<N>> taylor(const Box<N>& x, int n) const {
    std::array<UpInterval, N> u;
    for (int i = 0; i < N; ++i) u[i] = UpInterval(x[i]);
    std::vector<std::array<UpInterval, N>> raw;
    {
      UpwardRounding up;
      raw = replay(u, n);
    }
    return to_boxes(raw);
  }

  // Encloses the solutions from every point of the box x0 at time t0 up to t1 (t1 >= t0).
  Result<N> integrate(const Box<N>& x0, double t0, double t1) const {
    return integrate(x0, t0, t1, [](const Step<N>&) { return false; });
  }
  // The same, ending early (ok and stopped) after the first step for which stop(step) holds.
  template <class Stop>
  Result<N> integrate(const Box<N>& x0, double t0, double t1, Stop&& stop) const {
    Result<N> res;
    res.t_reached = t0;
    res.end = x0;
    res.diagnostic = check_positive();
    if (!res.diagnostic.empty()) return res;
    const int n = opt_.effective_order();
    Set set = initial_set(x0);
    double t = t0;
    double h_next = opt_.h_max;
    double ratio = 1.0;
    long count = 0;
    while (t < t1) {
      if (++count > opt_.max_steps) {
        res.diagnostic =
            where(t, res.end) + ": more than " + std::to_string(opt_.max_steps) + " steps";
        return res;
      }
      std::string why;
      bool stepped = false;
      try {
        stepped = step(n, t, t1, h_next, ratio, set, res, why);
      } catch (const DomainError& e) {
        why = e.what();
      }
      if (!stepped) {
        res.diagnostic = where(t, res.end) + ": " + why;
        return res;
      }
      t = res.steps.back().t.hi();
      res.t_reached = t;
      res.end = res.steps.back().end;
      if (stop(res.steps.back())) {
        res.stopped = true;
        break;
      }
    }
    res.ok = true;
    return res;
  }

 private:
  // Empty, or why Options::positive is not a list of components.
  std::string check_positive() const {
    for (int i : opt_.positive) {
      if (i < 0 || i >= N) {
        return "Options::positive names component " + std::to_string(i) + " of a system with " +
               std::to_string(N) + " components";
      }
    }
    return "";
  }
  std::string where(double t, const Box<N>& x) const {
    std::ostringstream s;
    s.precision(17);
    s << "cannot continue from t = " << t << ", state " << format_box<N>(x, opt_.names);
    return s.str();
  }
  std::string name(int i) const {
    return static_cast<int>(opt_.names.size()) > i ? opt_.names[i] : "u" + std::to_string(i);
  }

  // The replay, under UpwardRounding held by the caller; T is UpInterval or Grad<N>.
  template <class T>
  std::vector<std::array<T, N>> replay(const std::array<T, N>& x, int n) const {
    const int stride = n + 1;
    std::vector<T> c(tape_.nodes().size() * stride, T(0.0));
    for (int i = 0; i < N; ++i) c[i * stride] = x[i];
    std::vector<std::array<T, N>> out(n + 1);
    for (int k = 0; k <= n; ++k) {
      if (k > 0) {
        const UpInterval kk(static_cast<double>(k));
        for (int i = 0; i < N; ++i) c[i * stride + k] = c[tape_.outputs()[i] * stride + k - 1] / kk;
      }
      if (k < n) tape_.coefficient(c, stride, k);
      for (int i = 0; i < N; ++i) out[k][i] = c[i * stride + k];
    }
    return out;
  }
  static std::vector<Box<N>> to_boxes(const std::vector<std::array<UpInterval, N>>& raw) {
    std::vector<Box<N>> out(raw.size());
    for (std::size_t k = 0; k < raw.size(); ++k) {
      for (int i = 0; i < N; ++i) out[k][i] = raw[k][i].interval();
    }
    return out;
  }

  // sum_k c_k s^k by Horner, componentwise.
  static Box<N> horner(const std::vector<Box<N>>& c, const Interval& s, int n) {
    Box<N> v;
    for (int i = 0; i < N; ++i) {
      Interval acc = c[n][i];
      for (int k = n - 1; k >= 0; --k) acc = acc * s + c[k][i];
      v[i] = acc;
    }
    return v;
  }

  // sum_{k=1}^n c_k s^k by Horner, componentwise: the Taylor map less its constant term.
  static Box<N> increment(const std::vector<Box<N>>& c, const Interval& s, int n) {
    Box<N> v;
    for (int i = 0; i < N; ++i) {
      Interval acc = c[n][i];
      for (int k = n - 1; k >= 1; --k) acc = acc * s + c[k][i];
      v[i] = acc * s;
    }
    return v;
  }

  // The rigorous inverse of a double matrix Q close to orthogonal: with C = Q^T and
  // E = I - C Q, ||Q^-1 - C||_inf <= ||E|| ||C|| / (1 - ||E||) when ||E||_inf < 1.
  static bool inverse_enclosure(const Matrix& Q, IMat& inv) {
    const Matrix C = Q.transpose();
    const IMat Ci = C.template cast<Interval>();
    const IMat E = IMat::Identity() - Ci * Q.template cast<Interval>();
    Interval e(0.0), cn(0.0);
    for (int i = 0; i < N; ++i) {
      Interval re(0.0), rc(0.0);
      for (int j = 0; j < N; ++j) {
        re = re + Interval(E(i, j).mag());
        rc = rc + Interval(std::fabs(C(i, j)));
      }
      e = max(e, re);
      cn = max(cn, rc);
    }
    if (!(e.hi() < 1.0)) return false;
    const double delta = (e * cn / (1.0 - e)).hi();
    inv = Ci.unaryExpr([&](const Interval& x) { return x + Interval(-delta, delta); });
    return true;
  }

  struct Set {
    Eigen::Matrix<double, N, 1> xh;
    Matrix C = Matrix::Identity(), B = Matrix::Identity();
    IVector<N> r0, r;
    IVector<N> hull() const {
      // The small parts first: one rounding at the magnitude of the state.
      return xh.template cast<Interval>() +
             (C.template cast<Interval>() * r0 + B.template cast<Interval>() * r);
    }
  };

  // The box x0 as the set x_hat + C r0 + B r: x_hat its midpoint, C = B = I, r = 0.
  static Set initial_set(const Box<N>& x0) {
    Set set;
    for (int i = 0; i < N; ++i) {
      set.xh[i] = x0[i].mid();
      set.r0[i] = x0[i] - set.xh[i];
      set.r[i] = Interval(0.0);
    }
    return set;
  }

  // The Taylor coefficients of the step: at x_hat and over the hull, with their Jacobians.
  struct Coefficients {
    std::vector<Box<N>> pc, hc;  // c_k at x_hat and over the hull
    std::vector<IMat> dc;        // the Jacobians of c_k over the hull
  };

  // One step from t toward t1 of the set, appended to res; false (with why) when none can be made.
  bool step(int n, double t, double t1, double& h_next, double& ratio, Set& set, Result<N>& res,
            std::string& why) const {
    // The hull of the current set, and the point x_hat.
    const IVector<N> hullv = set.hull();
    Coefficients co;
    if (!coefficients(n, hullv, set.xh, co, why)) return false;
    const double target = error_target(set.xh, hullv);
    const double h_points = point_step(n, co.pc, target);
    std::string last_failure = "no step attempted";
    int shrink_tries = 0;
    for (double h = first_trial(h_points, ratio, h_next, t1 - t); h >= opt_.h_min || t + h >= t1;
         h *= 0.5) {
      const double tn = (t + h >= t1) ? t1 : t + h;
      if (tn <= t) break;
      const Interval hh = Interval(tn) - Interval(t);
      Step<N> s;
      std::array<Interval, N> cy;
      if (!apriori(n, co.hc, Interval(0.0, hh.hi()), s.enclosure, cy, last_failure)) continue;
      const Interval hp = power_n1(hh, n);
      // The remainder c_{n+1}(Y) h^{n+1} is over the whole-step box Y, so it can be far
      // larger than the point coefficients predict: shrink the step until it meets the target.
      const double rem = remainder_mag(cy, hp);
      if (rem > target && tn < t1 && shrink_tries++ < 30) {
        const double f = 0.9 * std::pow(target / rem, 1.0 / (n + 1));
        h = 2.0 * h * std::clamp(f, 0.1, 0.9);  // the loop halves it again
        continue;
      }
      Set next;
      if (!lohner(n, co, hh, cy, hp, set, next, s.end)) {
        last_failure = "the enclosure is no longer finite";
        continue;
      }
      s.t = Interval(t, tn);
      s.order = n;
      set = next;
      h_next = h;
      if (std::isfinite(h_points) && tn < t1) ratio = std::fmin(1.0, 1.1 * h / h_points);
      res.steps.push_back(s);
      return true;
    }
    why =
        "step size below h_min = " + std::to_string(opt_.h_min) + "; last failure: " + last_failure;
    return false;
  }

  // The coefficients c_0..c_n at the point xh and (with their Jacobians) over the hull hullv.
  bool coefficients(int n, const IVector<N>& hullv, const Eigen::Matrix<double, N, 1>& xh,
                    Coefficients& co, std::string& why) const {
    std::array<Grad<N>, N> gx;
    std::array<UpInterval, N> px;
    for (int i = 0; i < N; ++i) {
      gx[i] = Grad<N>(UpInterval(hullv[i]));
      gx[i].d[i] = UpInterval(1.0);
      px[i] = UpInterval(xh[i]);
    }
    try {
      std::vector<std::array<Grad<N>, N>> gc;
      std::vector<std::array<UpInterval, N>> praw;
      {
        UpwardRounding up;
        gc = replay(gx, n);
        praw = replay(px, n);
      }
      co.pc = to_boxes(praw);
      co.hc.resize(n + 1);
      co.dc.resize(n + 1);
      for (int k = 0; k <= n; ++k) {
        for (int i = 0; i < N; ++i) {
          co.hc[k][i] = gc[k][i].v.interval();
          for (int j = 0; j < N; ++j) co.dc[k](i, j) = gc[k][i].d[j].interval();
        }
      }
    } catch (const DomainError& e) {
      why = std::string("Taylor coefficients at the current set: ") + e.what();
      return false;
    }
    return true;
  }

  // The local error target: tol against the state's magnitude or, over a wide set (where the
  // remainder cannot reach tol), width_tol against the set's width.
  double error_target(const Eigen::Matrix<double, N, 1>& xh, const IVector<N>& hullv) const {
    double scale = 1.0;
    for (int i = 0; i < N; ++i) scale = std::fmax(scale, std::fabs(xh[i]));
    double width = 0;
    for (int i = 0; i < N; ++i) width = std::fmax(width, hullv[i].width());
    return std::fmax(opt_.tol * scale, opt_.width_tol * width);
  }

  // The step size from the last two coefficients at x_hat; infinite when both vanish.
  static double point_step(int n, const std::vector<Box<N>>& pc, double target) {
    double h = std::numeric_limits<double>::infinity();
    for (int k = std::max(1, n - 1); k <= n; ++k) {
      double m = 0;
      for (int i = 0; i < N; ++i) m = std::fmax(m, pc[k][i].mag());
      if (m > 0) h = std::fmin(h, std::pow(target / m, 1.0 / k));
    }
    return h;
  }

  // The first step tried: the point estimate times the ratio of the accepted step to it,
  // carried from step to step, at most h_max; without an estimate twice the last step.
  double first_trial(double h_points, double ratio, double h_next, double rest) const {
    double h = h_points;
    if (std::isfinite(h)) h *= ratio;
    h = std::fmin(h, opt_.h_max);
    if (!std::isfinite(h)) h = std::fmin(rest, 2.0 * h_next);
    return h;
  }

  // x^{n+1}, by n + 1 products.
  static Interval power_n1(const Interval& x, int n) {
    Interval p(1.0);
    for (int k = 0; k <= n; ++k) p = p * x;
    return p;
  }

  // max_i |c_{n+1,i}(Y) h^{n+1}|: the size of the remainder.
  static double remainder_mag(const std::array<Interval, N>& cy, const Interval& hp) {
    double rem = 0;
    for (int i = 0; i < N; ++i) rem = std::fmax(rem, (cy[i] * hp).mag());
    return rem;
  }

  // The Jacobian over the hull of the Taylor map: sum_k dc_k h^k by Horner.
  static IMat jacobian(const std::vector<IMat>& dc, const Interval& hh, int n) {
    IMat J = dc[n];
    for (int k = n - 1; k >= 0; --k) J = J * hh + dc[k];
    return J;
  }

  // The Lohner update of the set over the step hh into next, and the end enclosure; false
  // when that is not finite. The Taylor map at x_hat as x_hat + d, the increment
  // d = sum_{k>=1} c_k h^k + R kept apart from x_hat: then no rounding happens at the
  // magnitude of the state, only at that of the increment. With x_hat + d = x_hat' + z
  // (x_hat' = x_hat + mid d in double, and z = (x_hat - x_hat') + d, the difference exact in
  // most cases), JC = J C, JB = J B: phi(x) in x_hat' + C' r0 + (JC - C') r0 + z + JB r,
  // C' = mid(JC); then B' = Q of mid(JB) and r' = (B'^-1 JB) r + B'^-1 (z + (JC - C') r0).
  bool lohner(int n, const Coefficients& co, const Interval& hh, const std::array<Interval, N>& cy,
              const Interval& hp, const Set& set, Set& next, Box<N>& end) const {
    const Box<N> inc = increment(co.pc, hh, n);
    const IMat J = jacobian(co.dc, hh, n);
    const IMat JC = J * set.C.template cast<Interval>();
    const IMat JB = J * set.B.template cast<Interval>();
    Eigen::Matrix<double, N, 1> xn;
    IVector<N> z;
    for (int i = 0; i < N; ++i) {
      const Interval d = inc[i] + cy[i] * hp;
      xn[i] = set.xh[i] + d.mid();
      z[i] = (Interval(set.xh[i]) - Interval(xn[i])) + d;
    }
    const IVector<N> dz = z + JC * set.r0 + JB * set.r;  // phi(x) - x_hat'
    const Matrix Cn = mid<N, N>(JC);
    z = z + (JC - Cn.template cast<Interval>()) * set.r0;
    Matrix Q;
    IMat Qinv;
    orthogonal_basis(mid<N, N>(JB), set.r, Q, Qinv);
    const IVector<N> rn = (Qinv * JB) * set.r + Qinv * z;
    next = Set{xn, Cn, Q, set.r0, rn};
    const IVector<N> direct = xn.template cast<Interval>() + dz;
    return end_enclosure(direct, next, end);
  }

  // B' = Q of the QR factorization of Am, its columns sorted by their length in the set
  // (Am_j |r_j|, longest first), with the rigorous inverse; the identity when that fails.
  static void orthogonal_basis(const Matrix& Am, const IVector<N>& r, Matrix& Q, IMat& Qinv) {
    std::array<int, N> perm;
    std::iota(perm.begin(), perm.end(), 0);
    std::array<double, N> len;
    for (int j = 0; j < N; ++j) len[j] = Am.col(j).norm() * r[j].mag();
    std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return len[a] > len[b]; });
    Matrix P;
    for (int j = 0; j < N; ++j) P.col(j) = Am.col(perm[j]);
    Q = Eigen::HouseholderQR<Matrix>(P).householderQ();
    if (!Q.allFinite() || !inverse_enclosure(Q, Qinv)) {
      Q = Matrix::Identity();
      Qinv = IMat::Identity();
    }
  }

  // End enclosure: the new set's hull, intersected with the direct x_hat' + dz; false when
  // it is not finite.
  static bool end_enclosure(const IVector<N>& direct, const Set& next, Box<N>& end) {
    const IVector<N> setv = next.hull();
    bool finite = true;
    for (int i = 0; i < N; ++i) {
      end[i] = intersect(direct[i], setv[i]);
      finite = finite && std::isfinite(end[i].lo()) && std::isfinite(end[i].hi());
    }
    return finite;
  }

  // The high-order a-priori enclosure over [t, t + h]: Y with
  // Z + c_{n+1}(Y) H^{n+1} subset int(Y), Z = sum_{k<=n} c_k(hull) H^k, H = [0, h].
  // On success Y is that (tighter) left-hand side and cy = c_{n+1}(Y_tested).
  bool apriori(int n, const std::vector<Box<N>>& hc, const Interval& H, Box<N>& Y,
               std::array<Interval, N>& cy, std::string& failure) const {
    const Box<N> Z = horner(hc, H, n);
    const Interval Hp = power_n1(H, n);
    Box<N> guess;
    for (int i = 0; i < N; ++i) {
      const double w = Z[i].width() * 0.1 + std::fabs(Z[i].mid()) * 1e-14 + 1e-300;
      guess[i] = Z[i] + Interval(-w, w);
    }
    for (int attempt = 0; attempt < 4; ++attempt) {
      for (int p : opt_.positive) {
        if (!(guess[p].lo() > 0)) {
          failure = "the enclosure over the step reaches " + name(p) + " <= 0 (" + name(p) +
                    " in [" + fmt(guess[p].lo()) + ", " + fmt(guess[p].hi()) + "])";
          return false;
        }
      }
      std::vector<Box<N>> yc;
      try {
        yc = taylor(guess, n + 1);
      } catch (const DomainError& e) {
        failure = std::string("Taylor coefficients over the a-priori box: ") + e.what();
        return false;
      }
      Box<N> E;
      bool inside = true;
      for (int i = 0; i < N; ++i) {
        E[i] = Z[i] + yc[n + 1][i] * Hp;
        inside = inside && guess[i].interior_contains(E[i]);
      }
      if (inside) {
        Y = E;
        for (int i = 0; i < N; ++i) cy[i] = yc[n + 1][i];
        return true;
      }
      for (int i = 0; i < N; ++i) {
        const Interval u = Interval::hull(guess[i], E[i]);
        const double w = u.width() * 0.5 + 1e-300;
        guess[i] = u + Interval(-w, w);
      }
    }
    failure = "the a-priori enclosure test failed";
    return false;
  }

  static std::string fmt(double x) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
  }

  Tape tape_;
  Options opt_;
};

}  // namespace ovm::ode
