// An MPFR number that owns its storage (init on construction, clear on destruction), for the
// library's own correctly rounded evaluations. The tests keep a separate reference
// (tests/support/mpfr_ref.hpp) on purpose.
#pragma once

#include <mpfr.h>

namespace ovm {

class MpfrValue {
 public:
  explicit MpfrValue(mpfr_prec_t prec) { mpfr_init2(v_, prec); }
  ~MpfrValue() { mpfr_clear(v_); }
  MpfrValue(const MpfrValue&) = delete;
  MpfrValue& operator=(const MpfrValue&) = delete;
  mpfr_ptr get() { return v_; }

 private:
  mpfr_t v_;
};

}  // namespace ovm
