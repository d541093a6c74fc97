// Every valid input ends in a verdict: where an enclosure is too wide for a formula's domain
// (a wide parameter box, an extreme parameter), a constant is enclosed over pieces of the
// parameter box, and a claim that still cannot be decided is `inconclusive` with the reason,
// while the other claims of its part are still decided.
#pragma once

#include <deque>
#include <optional>
#include <string>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/model/params.hpp"

namespace ovm {

// timed_claim, with a DomainError (an enclosure outside a formula's domain) reported as the
// claim `id` undecided: verdict inconclusive, the reason in details.why.
template <class F>
Claim guarded_claim(const std::string& id, F&& make) {
  return timed_claim([&] {
    try {
      return make();
    } catch (const DomainError& e) {
      Claim c;
      c.id = id;
      c.statement = "not decided: an enclosure left the domain of a formula";
      c.method = "interval evaluation over the whole parameter box";
      c.verdict = Verdict::inconclusive;
      c.details = {{"why", e.what()}};
      return c;
    }
  });
}

// Appends the finding make() returns; where its enclosures leave a formula's domain, a note
// that it could not be evaluated, with the reason.
template <class F>
void add_finding(Certificate& c, F&& make) {
  try {
    c.findings.push_back(make());
  } catch (const DomainError& e) {
    c.findings.push_back(std::string("(A finding could not be evaluated on this parameter box: ") +
                         e.what() + ")");
  }
}

// An enclosure f(p) over the parameter box p (an Interval, or a struct of them with a
// fieldwise `hull`): f over the whole box, or, where that leaves a formula's domain, the hull
// of f over the pieces of a bisection (widest parameter first, breadth first), with at most
// max_pieces evaluations. nullopt, with the reason in *why, when some piece still cannot be
// enclosed.
template <class F, class Hull>
auto enclose_over_pieces(const Params<Interval>& p, F&& f, Hull&& hull, std::string* why,
                         int max_pieces = 256) -> std::optional<decltype(f(p))> {
  std::deque<Params<Interval>> queue{p};
  std::optional<decltype(f(p))> out;
  for (int evaluations = 1; !queue.empty(); ++evaluations) {
    const Params<Interval> q = queue.front();
    queue.pop_front();
    try {
      const auto v = f(q);
      out = out ? hull(*out, v) : v;
    } catch (const DomainError& e) {
      Params<Interval> left, right;
      if (evaluations + static_cast<int>(queue.size()) + 2 > max_pieces ||
          !bisect_widest(q, left, right)) {
        if (why) *why = e.what();
        return std::nullopt;
      }
      queue.push_back(left);
      queue.push_back(right);
    }
  }
  return out;
}

// f(), or the whole line [-inf, inf] (a valid but empty enclosure) where f's enclosures leave
// a formula's domain.
template <class F>
Interval enclosure_or_whole(F&& f) {
  try {
    return f();
  } catch (const DomainError&) {
    return Interval::whole();
  }
}

// The same as a Constant: the enclosure, or [-inf, inf] with a note that says why not.
template <class F>
Constant constant_over_pieces(const std::string& name, const std::string& note,
                              const Params<Interval>& p, F&& f) {
  std::string why;
  const std::optional<Interval> v = enclose_over_pieces(p, f, &Interval::hull, &why);
  if (v) return {name, *v, note};
  return {name, Interval::whole(), note + "; not enclosed: " + why};
}

}  // namespace ovm
