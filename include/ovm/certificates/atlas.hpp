// The atlas (issue 9): every rigorous claim of the constants, barrier and region certificates
// and the flow lemmas that are parameter statements (flow_lemmas.hpp) over a whole parameter box,
// by a binary-split tree of the box. Each node's fate depends only on the node (its box and the
// options), so the pieces and verdicts do not depend on the number of threads or processes; "claim
// C holds on the box" is proved only when every leaf proved it (on itself or on an ancestor, which
// contains it).
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/certificates/certificate.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/params.hpp"

namespace ovm::atlas {

// A parameter box in the order of param_names(): alpha, beta, d, v0, x0, y0.
using Box = std::array<Interval, 6>;
Box box_of(const Params<Interval>& p);
Params<Interval> params_of(const Box& b);
// A scenario whose decimals are the exact values of the box's double endpoints.
Scenario scenario_of(const Box& b, const std::string& name);
nlohmann::json box_json(const Box& b);       // [[lo_hex, hi_hex], ...], exact
Box box_from_json(const nlohmann::json& j);  // throws std::invalid_argument
std::string exact_decimal(double x);         // the decimal expansion of x, all of its digits

// The scaling symmetry of the model (README, "certify-atlas"): x = d xi, t = d tau maps the
// parameters (alpha, beta, d, v0, x0, y0) to (alpha d, beta/d, 1, v0, x0/d, y0) and every claim
// of the atlas to the same claim of the image, so a box is proved by proving a box that
// contains its image, with one parameter fewer. The enclosing box, outward rounded.
Box reduce_d(const Box& b);

// The parts of the certificate that the atlas proves piecewise, in order.
const std::vector<std::string>& part_names();  // "constants", "barrier", "region", "flow"
// The part "longcollision" (no claims; the P:longcollision factor from the barrier
// certificate's K_phi_1, K_phi_2 on the evaluated box): it comes with every evaluation that
// runs the barrier part, and every evaluated leaf that did not computes it on its own box once
// the tree is done, so that a piece's factor is not an ancestor's inherited bound. It never
// decides a fate; a leaf's factor is the intersection of its own and its ancestors' (each
// encloses it on the leaf).
const std::string& factor_part();
// Every (part, claim id) the atlas decides: each part's fixed list of claims, then any other id
// a node recorded. Fixed, so that a part that failed on every piece (and so recorded no claim)
// still has its claims in the summary, inconclusive, instead of silently missing from it.
std::vector<std::pair<std::string, std::string>> atlas_claim_keys(const nlohmann::json& nodes);

struct Options {
  int max_depth = 16;  // nodes at this depth are not split
  // Nodes above this depth are split even where every claim is proved, and every node down
  // to it runs every part: the maps and the constants' ranges at that resolution at least.
  int min_depth = 0;
  long max_pieces = 1000000;  // evaluations (deterministic: first ones in breadth-first order)
  double time_limit = 0;      // seconds, 0: none (not reproducible: leaves pending nodes)
  long region_boxes = 1000;   // branch-and-bound boxes of E:digammaclaim per piece
  int threads = 1;
  int samples = 5;                 // sampled parameter points for the overestimation table
  bool reduce_d = false;           // certify the image of the box under the d-scaling (reduce_d)
  nlohmann::json to_json() const;  // the options the verdicts depend on
};

// One evaluation of the parts `parts` on a box: the claims (verdict, margin, witness, part)
// and the constants; exceptions become inconclusive claims with the reason.
nlohmann::json evaluate_piece(const Box& b, const std::vector<std::string>& parts,
                              const Options& o);
// The region part's record of a piece that proves E:digammaclaim with this bound and cover,
// exactly as evaluate_piece writes it (null when the bound does not prove the claim): what
// check-atlas compares a recorded cover's piece with.
nlohmann::json proved_region_record(const Interval& digamma_max, const nlohmann::json& cover);
// The same, as a task string for a remote worker and its result string.
std::string task_string(const std::string& path, const Box& b,
                        const std::vector<std::string>& parts, const Options& o);
std::string evaluate_task(const std::string& task);  // {"path", "result"}

// Remote workers (MPI ranks); the local threads need none.
class Remote {
 public:
  virtual ~Remote() = default;
  virtual int workers() const = 0;
  virtual void send(int worker, const std::string& task) = 0;
  // A finished result {worker, result string}, if one has arrived.
  virtual std::optional<std::pair<int, std::string>> poll() = 0;
};

// The tree: nodes by path ("" the root, then '0' left, '1' right), with each evaluated node's
// result and each split.
struct Node {
  Box box;
  std::optional<nlohmann::json> result;  // null while pending
  int split_param = -1;                  // index into param_names(), -1 for a leaf
  double split_at = 0;
};
struct Atlas {
  Scenario scenario;
  Box root;
  Options options;
  std::map<std::string, Node> nodes;    // every node of the tree, leaves and splits
  std::vector<nlohmann::json> samples;  // {point, result} at sampled parameters
  bool stopped = false;                 // time limit or signal: some nodes pending
  double seconds = 0;
};

// The decision for an evaluated node: "proved", "refuted", or "split" / "inconclusive".
std::string fate(const Atlas& a, const std::string& path);
// The children of a box split at the double m of parameter k (exact halves of the tree).
std::pair<Box, Box> split_box(const Box& b, int k, double m);
// The parameter to split (widest relative to the root) and where, or -1 when none can be.
int split_choice(const Box& root, const Box& b, double* at);
// The split the tree makes (atlas_split.cpp): the side k that maximizes split_scores, the
// summed relative width, over the box with only side k kept (the other sides at their
// midpoints), of the closed forms that the open parts' enclosures are built from (alpha,
// beta, x_inf, ybar, x_dagger, phi_lower, varpi_dagger, per part); so a side that the failing
// claims hardly depend on is not halved for nothing. split_choice where no score is positive;
// -1 when no side can be split. Depends on the box and the open parts alone.
std::array<double, 6> split_scores(const Box& b, const std::vector<std::string>& open_parts);
int split_for(const Box& root, const Box& b, const std::vector<std::string>& open_parts,
              double* at);

struct RunControl {
  std::filesystem::path checkpoint;         // empty: none
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler
  Remote* remote = nullptr;
};
Atlas run_atlas(const Scenario& s, const Options& o, const RunControl& control);

// The whole-box certificate (proof "atlas"): per claim proved / refuted / inconclusive with
// the fraction of the volume proved, the constants' ranges (hull over the leaves), and the
// tree in extra (atlas.json); write_atlas adds atlas.md's figures.
Certificate atlas_certificate(const Atlas& a);
void write_atlas(const Certificate& c, const std::filesystem::path& dir);

// The verdict of claim `id` of `part` on leaf `path`: from the nearest evaluated node that ran
// the part (the leaf, or an ancestor that proved it); {verdict, node path}.
std::pair<std::string, std::string> claim_at(const nlohmann::json& nodes_by_path,
                                             const std::string& path, const std::string& part,
                                             const std::string& id);
// The volume of a box relative to the root, over the sides that are boxes in the root.
double relative_volume(const Box& root, const Box& b);

}  // namespace ovm::atlas
