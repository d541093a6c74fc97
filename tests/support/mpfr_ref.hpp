// An independent high-precision reference (MPFR, 256 bits, round to nearest) for the tests.
// Written separately from the model templates on purpose: it is the second computation that
// the interval enclosures are checked against.
#pragma once

#include <mpfr.h>

#include <string>

#include "ovm/arithmetic/interval.hpp"

namespace ref {

inline constexpr mpfr_prec_t kPrec = 256;

class Big {
 public:
  Big() {
    mpfr_init2(v_, kPrec);
    mpfr_set_zero(v_, 1);
  }
  Big(double x) {
    mpfr_init2(v_, kPrec);
    mpfr_set_d(v_, x, MPFR_RNDN);
  }  // NOLINT
  explicit Big(const std::string& decimal) {
    mpfr_init2(v_, kPrec);
    mpfr_set_str(v_, decimal.c_str(), 10, MPFR_RNDN);
  }
  Big(const Big& o) {
    mpfr_init2(v_, kPrec);
    mpfr_set(v_, o.v_, MPFR_RNDN);
  }
  Big& operator=(const Big& o) {
    mpfr_set(v_, o.v_, MPFR_RNDN);
    return *this;
  }
  ~Big() { mpfr_clear(v_); }
  mpfr_ptr get() { return v_; }
  mpfr_srcptr get() const { return v_; }
  double to_double() const { return mpfr_get_d(v_, MPFR_RNDN); }

 private:
  mpfr_t v_;
};

Big operator+(const Big& a, const Big& b);
Big operator-(const Big& a, const Big& b);
Big operator*(const Big& a, const Big& b);
Big operator/(const Big& a, const Big& b);
Big operator-(const Big& a);
bool operator<(const Big& a, const Big& b);
Big sqrt(const Big& a);
Big exp(const Big& a);
Big expm1(const Big& a);
Big log(const Big& a);
Big log1p(const Big& a);
Big tanh(const Big& a);
Big atanh(const Big& a);
Big cosh(const Big& a);
Big abs(const Big& a);
Big min(const Big& a, const Big& b);

// True when x lies in [I.lo, I.hi] exactly (no rounding in the comparison).
bool inside(const Big& x, const ovm::Interval& I);
std::string str(const Big& x, int digits = 25);

// The paper's closed forms at 256 bits, from decimal parameter strings.
struct Model {
  Big alpha, beta, d, v0, x0, y0;
  Model(const std::string& a, const std::string& b, const std::string& dd, const std::string& v,
        const std::string& x, const std::string& y);
  Big tanh2() const;
  Big V(const Big& u) const;
  Big x_inf() const;
  Big P(const Big& x) const;  // log(cosh) form, evaluated directly with cosh at 256 bits
  Big h0() const;
  Big ybar() const;
  Big xbar() const;  // Newton at 256 bits
  Big x_dagger() const;
  Big phi_lower() const;
  Big varpi_dagger() const;
  Big delta_bar() const;
  Big fprime_bound_paper() const;
  Big fprime_sup() const;  // 3 sqrt(3) / (8 sqrt(alpha beta)), by calculus
};

}  // namespace ref
