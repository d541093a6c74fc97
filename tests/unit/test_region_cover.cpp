// The cover of E:digammaclaim that certify-atlas stores and check-atlas re-verifies without
// search: the prover's own cover is accepted at its bound, and refused for a bound below the
// sup, with a leaf removed, with a split turned into a leaf, or garbled; the packing of the
// trees round-trips and refuses malformed text.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "ovm/certificates/atlas_check.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/provers/region.hpp"

namespace {

using ovm::DigammaCover;

struct Found {
  ovm::Region2dMaximum m;
  DigammaCover cover;
};

const Found& default_cover() {
  static const Found f = [] {
    Found r;
    r.m = ovm::certify_digamma_max(ovm::default_scenario().enclosure(), 3000, 2, &r.cover);
    return r;
  }();
  return f;
}

// The transition tree with the most splits (the default needs some).
std::size_t largest_tree(const DigammaCover& c) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < c.transition.size(); ++i) {
    if (c.transition[i].size() > c.transition[at].size()) at = i;
  }
  return at;
}

TEST(RegionCover, TheProversCoverIsAcceptedAtItsBound) {
  const Found& f = default_cover();
  const auto p = ovm::default_scenario().enclosure();
  ASSERT_LT(f.m.value.hi(), 0.0);
  ASSERT_EQ(f.cover.transition.size(), 32u);
  EXPECT_GT(f.cover.transition[largest_tree(f.cover)].size(), 1u);
  EXPECT_EQ(ovm::check_digamma_cover(p, f.cover, f.m.value.hi()), "");
  EXPECT_EQ(ovm::check_digamma_cover(p, f.cover, 0.0), "");  // the claim digamma <= 0
}

TEST(RegionCover, ABoundBelowTheSupIsRefused) {
  const Found& f = default_cover();
  const auto p = ovm::default_scenario().enclosure();
  // Below the value attained at a point of the region: no cover can bound it.
  const double below = f.m.value.lo() - 1e-6 * std::fabs(f.m.value.lo());
  EXPECT_NE(ovm::check_digamma_cover(p, f.cover, below), "");
}

TEST(RegionCover, ATamperedCoverIsRefused) {
  const Found& f = default_cover();
  const auto p = ovm::default_scenario().enclosure();
  const double bound = f.m.value.hi();
  const std::size_t k = largest_tree(f.cover);
  // A leaf removed: the tree ends early.
  DigammaCover t = f.cover;
  t.transition[k].pop_back();
  EXPECT_NE(ovm::check_digamma_cover(p, t, bound).find("ends early"), std::string::npos);
  // A split turned into a leaf: the parent's bound is too coarse, or nodes are left over.
  t = f.cover;
  const std::size_t split = t.transition[k].find_first_of("xt");
  ASSERT_NE(split, std::string::npos);
  t.transition[k][split] = 'l';
  EXPECT_NE(ovm::check_digamma_cover(p, t, bound), "");
  // A slice dropped, a letter that is no split, the left part's slices cut short.
  t = f.cover;
  t.transition.pop_back();
  EXPECT_NE(ovm::check_digamma_cover(p, t, bound), "");
  t = f.cover;
  t.transition[k][0] = 'q';
  EXPECT_NE(ovm::check_digamma_cover(p, t, bound), "");
  t = f.cover;
  t.left_slopes.pop_back();
  EXPECT_NE(ovm::check_digamma_cover(p, t, bound), "");
}

TEST(RegionCover, TreesPackAndUnpack) {
  for (const std::string s : {"", "l", "xll", "tlxll", "sllsll", "xxllxlltll"}) {
    const std::string packed = ovm::atlas::pack_tree(s);
    EXPECT_EQ(ovm::atlas::unpack_tree(packed), s) << packed;
    EXPECT_LE(packed.size(), s.size() / 3 + 4);
  }
  for (const std::string bad : {"", "3", ":l", "4:0", "1:00", "x:0", "1:*"}) {
    EXPECT_THROW(ovm::atlas::unpack_tree(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(ovm::atlas::pack_tree("lq"), std::invalid_argument);
  const DigammaCover& c = default_cover().cover;
  const DigammaCover back = ovm::atlas::cover_from_json(ovm::atlas::cover_json(c));
  EXPECT_EQ(back.left_slopes, c.left_slopes);
  EXPECT_EQ(back.left_values, c.left_values);
  EXPECT_EQ(back.transition, c.transition);
}

}  // namespace
