// Eigen support for ovm::Interval: matrices and vectors of intervals (Lohner's method in
// ode.hpp). Only the ring operations are used; each is the outward-rounded interval one.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "ovm/arithmetic/interval.hpp"

namespace Eigen {

template <>
struct NumTraits<ovm::Interval> : GenericNumTraits<ovm::Interval> {
  using Real = ovm::Interval;
  using NonInteger = ovm::Interval;
  using Nested = ovm::Interval;
  using Literal = ovm::Interval;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 8,
    MulCost = 16
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};

// Products of an interval matrix with a double matrix: the double is promoted exactly.
template <typename BinaryOp>
struct ScalarBinaryOpTraits<ovm::Interval, double, BinaryOp> {
  using ReturnType = ovm::Interval;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, ovm::Interval, BinaryOp> {
  using ReturnType = ovm::Interval;
};

}  // namespace Eigen

namespace ovm {

template <int R, int C>
using IMatrix = Eigen::Matrix<Interval, R, C>;
template <int R>
using IVector = Eigen::Matrix<Interval, R, 1>;

// Midpoints and radii of an interval matrix, as double matrices.
template <int R, int C>
Eigen::Matrix<double, R, C> mid(const IMatrix<R, C>& a) {
  return a.unaryExpr([](const Interval& x) { return x.mid(); });
}

}  // namespace ovm
