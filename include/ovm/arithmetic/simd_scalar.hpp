// One lane of the path simulation as a type of its own: the model templates of model.hpp run on
// it (P = double, S = Scalar) with the operations and elementary functions of the packet Vec of
// simd.hpp (exp and log of simd_math.hpp, tanh and log cosh of simd_model.hpp), so a path
// stepped one lane at a time (adaptive multilevel splitting, ams.cpp) has the bits the packet
// kernel gives it, on every machine and C library.
#pragma once

#include "ovm/arithmetic/simd_math.hpp"
#include "ovm/arithmetic/simd_model.hpp"

namespace ovm::simd {

struct Scalar {
  double v = 0;
  Scalar() = default;
  explicit Scalar(double a) : v(a) {}
};

inline Scalar operator+(Scalar a, Scalar b) {
  return Scalar(a.v + b.v);
}
inline Scalar operator-(Scalar a, Scalar b) {
  return Scalar(a.v - b.v);
}
inline Scalar operator*(Scalar a, Scalar b) {
  return Scalar(a.v * b.v);
}
inline Scalar operator/(Scalar a, Scalar b) {
  return Scalar(a.v / b.v);
}
inline Scalar operator-(Scalar a) {
  return Scalar(0.0 - a.v);  // as the packet's 0 - a (-0 and +0 alike)
}
inline Scalar operator+(Scalar a, double b) {
  return a + Scalar(b);
}
inline Scalar operator+(double a, Scalar b) {
  return Scalar(a) + b;
}
inline Scalar operator-(Scalar a, double b) {
  return a - Scalar(b);
}
inline Scalar operator-(double a, Scalar b) {
  return Scalar(a) - b;
}
inline Scalar operator*(Scalar a, double b) {
  return a * Scalar(b);
}
inline Scalar operator*(double a, Scalar b) {
  return Scalar(a) * b;
}
// The packet divides by a power of two as multiplication by its exact reciprocal, which gives
// the same correctly rounded result as the division done here.
inline Scalar operator/(Scalar a, double b) {
  return a / Scalar(b);
}
inline Scalar operator/(double a, Scalar b) {
  return Scalar(a) / b;
}

// The names the model templates call (found by argument-dependent lookup).
inline Scalar sqr(Scalar a) {
  return a * a;
}
inline Scalar sqrt(Scalar a) {
  return Scalar(psqrt(a.v));
}
inline Scalar abs(Scalar a) {
  return Scalar(pabs(a.v));
}
inline Scalar exp(Scalar a) {
  return Scalar(exp_lanes(a.v));
}
inline Scalar log(Scalar a) {
  return Scalar(log_lanes(a.v));
}
inline Scalar tanh(Scalar z) {
  return tanh_by_exp(z);
}
inline Scalar log_cosh(Scalar x) {
  return log_cosh_by_exp(x);
}

}  // namespace ovm::simd
