#include "ovm/arithmetic/decimal.hpp"

#include <gmp.h>

#include <cctype>

namespace ovm {

namespace {
bool digit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

// An integer of any size, for exponents.
class BigInt {
 public:
  BigInt() { mpz_init(v_); }
  explicit BigInt(const std::string& decimal) { mpz_init_set_str(v_, decimal.c_str(), 10); }
  ~BigInt() { mpz_clear(v_); }
  BigInt(const BigInt&) = delete;
  BigInt& operator=(const BigInt&) = delete;
  mpz_ptr get() { return v_; }
  mpz_srcptr get() const { return v_; }
  std::string str() const {
    std::string out(mpz_sizeinbase(v_, 10) + 2, '\0');
    mpz_get_str(out.data(), 10, v_);
    out.resize(std::char_traits<char>::length(out.c_str()));
    return out;
  }

 private:
  mpz_t v_;
};
}  // namespace

std::optional<Decimal> parse_decimal(std::string_view s) {
  std::size_t i = 0;
  int sign = 1;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) sign = s[i++] == '-' ? -1 : 1;
  std::string mantissa;  // all digits, the point removed
  long point = -1;       // digits before the point
  for (; i < s.size() && (digit(s[i]) || (s[i] == '.' && point < 0)); ++i) {
    if (s[i] == '.') {
      point = static_cast<long>(mantissa.size());
    } else {
      mantissa += s[i];
    }
  }
  if (mantissa.empty()) return std::nullopt;
  if (point < 0) point = static_cast<long>(mantissa.size());
  std::string e10 = "0";
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    e10 = i < s.size() && s[i] == '-' ? "-" : "";
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (i == s.size()) return std::nullopt;
    for (; i < s.size() && digit(s[i]); ++i) e10 += s[i];
  }
  if (i != s.size()) return std::nullopt;
  const std::size_t first = mantissa.find_first_not_of('0');
  Decimal d;
  if (first == std::string::npos) return d;  // zero, whatever its sign
  const std::size_t last = mantissa.find_last_not_of('0');
  d.sign = sign;
  d.digits = mantissa.substr(first, last - first + 1);
  BigInt e(e10);
  const long shift = static_cast<long>(point) - static_cast<long>(first);
  if (shift >= 0) {
    mpz_add_ui(e.get(), e.get(), static_cast<unsigned long>(shift));
  } else {
    mpz_sub_ui(e.get(), e.get(), static_cast<unsigned long>(-shift));
  }
  d.exponent = e.str();
  return d;
}

int compare(const Decimal& a, const Decimal& b) {
  if (a.sign != b.sign) return a.sign < b.sign ? -1 : 1;
  if (a.sign == 0) return 0;
  int mag = 0;  // compares |a| with |b|
  const BigInt ea(a.exponent), eb(b.exponent);
  const int ce = mpz_cmp(ea.get(), eb.get());
  if (ce != 0) {
    mag = ce < 0 ? -1 : 1;
  } else {
    const int c = a.digits.compare(b.digits);  // no trailing zeros: lexicographic is numeric
    mag = c < 0 ? -1 : (c > 0 ? 1 : 0);
  }
  return a.sign * mag;
}

}  // namespace ovm
