// Decimal numbers as written ("-1.25e-3"), read exactly: no rounding ever decides how two
// of them compare, however many digits they have or however small they are.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ovm {

struct Decimal {
  int sign = 0;                // -1, 0 or +1
  std::string digits;          // the significant digits, no leading or trailing zeros ("" for 0)
  std::string exponent = "0";  // value = sign * 0.digits * 10^exponent (an integer, any size)
};

// The exact value of a finite decimal (optional sign, digits with at most one point, optional
// exponent of any length), or nothing when `text` is not one.
std::optional<Decimal> parse_decimal(std::string_view text);

// Exact comparison: negative, zero or positive.
int compare(const Decimal& a, const Decimal& b);

}  // namespace ovm
