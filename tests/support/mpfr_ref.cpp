#include "mpfr_ref.hpp"

#include <vector>

namespace ref {

namespace {
using Bin = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);
using Un = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);
Big bin(Bin f, const Big& a, const Big& b) {
  Big r;
  f(r.get(), a.get(), b.get(), MPFR_RNDN);
  return r;
}
Big un(Un f, const Big& a) {
  Big r;
  f(r.get(), a.get(), MPFR_RNDN);
  return r;
}
}  // namespace

Big operator+(const Big& a, const Big& b) {
  return bin(mpfr_add, a, b);
}
Big operator-(const Big& a, const Big& b) {
  return bin(mpfr_sub, a, b);
}
Big operator*(const Big& a, const Big& b) {
  return bin(mpfr_mul, a, b);
}
Big operator/(const Big& a, const Big& b) {
  return bin(mpfr_div, a, b);
}
Big operator-(const Big& a) {
  return un(mpfr_neg, a);
}
bool operator<(const Big& a, const Big& b) {
  return mpfr_less_p(a.get(), b.get());
}
Big sqrt(const Big& a) {
  return un(mpfr_sqrt, a);
}
Big exp(const Big& a) {
  return un(mpfr_exp, a);
}
Big expm1(const Big& a) {
  return un(mpfr_expm1, a);
}
Big log(const Big& a) {
  return un(mpfr_log, a);
}
Big log1p(const Big& a) {
  return un(mpfr_log1p, a);
}
Big tanh(const Big& a) {
  return un(mpfr_tanh, a);
}
Big atanh(const Big& a) {
  return un(mpfr_atanh, a);
}
Big cosh(const Big& a) {
  return un(mpfr_cosh, a);
}
Big abs(const Big& a) {
  return un(mpfr_abs, a);
}
Big min(const Big& a, const Big& b) {
  return b < a ? b : a;
}

bool inside(const Big& x, const ovm::Interval& I) {
  return mpfr_cmp_d(x.get(), I.lo()) >= 0 && mpfr_cmp_d(x.get(), I.hi()) <= 0;
}

std::string str(const Big& x, int digits) {
  std::vector<char> buf(static_cast<std::size_t>(digits) + 32);
  mpfr_snprintf(buf.data(), buf.size(), "%.*Rg", digits, x.get());
  return buf.data();
}

Model::Model(const std::string& a, const std::string& b, const std::string& dd,
             const std::string& v, const std::string& x, const std::string& y)
    : alpha(a), beta(b), d(dd), v0(v), x0(x), y0(y) {}

Big Model::tanh2() const {
  return tanh(Big(2.0));
}
Big Model::V(const Big& u) const {
  return tanh(u - Big(2.0)) + tanh2();
}
Big Model::x_inf() const {
  return d * (Big(2.0) + atanh(v0 - tanh2()));
}
Big Model::P(const Big& x) const {
  const Big xi = x_inf();
  return alpha * d * (log(cosh(Big(2.0) - x / d)) - log(cosh(Big(2.0) - xi / d))) +
         alpha * (tanh2() - v0) * (x - xi);
}
Big Model::h0() const {
  return y0 * y0 / Big(2.0) + P(x0);
}
Big Model::ybar() const {
  return sqrt(Big(2.0) * (h0() + Big(1.0)));
}
Big Model::xbar() const {
  const Big target = h0() + Big(1.0);
  const Big xi = x_inf();
  Big x = xi + d;
  while (P(x) < target) x = xi + Big(2.0) * (x - xi);
  for (int i = 0; i < 200; ++i) {
    const Big dP = alpha * (V(x / d) - v0);
    x = x - (P(x) - target) / dP;
  }
  return x;
}
Big Model::x_dagger() const {
  return min(x0, d * (Big(2.0) + atanh(v0 / Big(2.0) - tanh2())));
}
Big Model::phi_lower() const {
  return Big(1.0) / (Big(1.0) / x_dagger() + Big(2.0) * ybar() / beta);
}
Big Model::varpi_dagger() const {
  const Big pl = phi_lower();
  return (alpha * v0 / Big(2.0)) / (alpha + Big(4.0) * beta / (pl * pl));
}
Big Model::delta_bar() const {
  return min(Big(1.0) / (Big(2.0) * ybar()), phi_lower() / Big(4.0));
}
Big Model::fprime_bound_paper() const {
  return Big(1.0) / sqrt(alpha * beta) +
         (alpha / Big(8.0)) * sqrt(Big(27.0) / (alpha * alpha * alpha * beta));
}
Big Model::fprime_sup() const {
  return Big(3.0) * sqrt(Big(3.0)) / (Big(8.0) * sqrt(alpha * beta));
}

}  // namespace ref
