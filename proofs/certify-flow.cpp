// certify-flow: the deterministic half of the paper (Section 3) for the scenario's initial data,
// a point or a box: T:absorbing, P:decreasing, L:collision, the boundary-region lemmas and
// L:collision_avoid quantitatively, with the certified minimum gap.
#include "ovm/certificates/flow.hpp"
#include "ovm/io/cli.hpp"

namespace {

// The options as given on the command line beside FlowOptions.
struct FlowArgs {
  std::string coords = "xy", bands = "on", cover = "boundary";
};

void add_flow_options(CLI::App& app, ovm::FlowOptions& o, FlowArgs& g) {
  app.add_option("--coordinates", g.coords,
                 "state of the integrator: xy (default) or xU (x and U = y + alpha x - "
                 "beta/x)");
  app.add_option("--bands", g.bands,
                 "on (default): cross the stiff near-collision phase by proved trapping bands "
                 "around the y-nullcline; off: the validated integrator alone");
  app.add_option("--box-cover", g.cover,
                 "boundary (default): a box of initial data (x0 and y0 both boxes) is enclosed "
                 "through its four edges, the interior following by the topology of the flow; "
                 "whole: the box itself is split into 2-D pieces (a segment always is)");
  app.add_option("--t-max", o.t_max,
                 "give up (inconclusive) when not captured by this time (default 5000)");
  app.add_option("--max-pieces", o.max_pieces,
                 "split the box of initial data (and parameters) into at most this many pieces "
                 "(default 1024)");
  app.add_option("--max-seconds", o.max_seconds,
                 "give up (inconclusive) when the enclosure takes longer (default 600)");
  app.add_option("--order", o.ode.order,
                 "Taylor order of the validated integrator (0: from --tol; at most 40)");
  app.add_option("--tol", o.ode.tol, "local error target per step (default 1e-17)");
}

// --coordinates and --bands into o.
void apply_flow_words(const FlowArgs& g, ovm::FlowOptions& o) {
  if (g.coords == "xy") {
    o.coordinates = ovm::FlowCoordinates::xy;
  } else if (g.coords == "xU") {
    o.coordinates = ovm::FlowCoordinates::xU;
  } else {
    throw ovm::BadInput("--coordinates must be xy or xU, got " + g.coords);
  }
  if (g.bands != "on" && g.bands != "off")
    throw ovm::BadInput("--bands must be on or off, got " + g.bands);
  o.bands = g.bands == "on";
  if (g.cover != "boundary" && g.cover != "whole") {
    throw ovm::BadInput("--box-cover must be boundary or whole, got " + g.cover);
  }
  o.box_cover = g.cover == "boundary" ? ovm::BoxCover::boundary : ovm::BoxCover::whole;
}

void validate_flow_ranges(const ovm::FlowOptions& o) {
  if (!(o.t_max > 0 && o.t_max <= 1e6)) throw ovm::BadInput("--t-max must be in (0, 1e6]");
  if (o.max_pieces < 1 || o.max_pieces > 1000000) {
    throw ovm::BadInput("--max-pieces must be in [1, 1000000]");
  }
  if (!(o.max_seconds > 0 && o.max_seconds <= 1e6)) {
    throw ovm::BadInput("--max-seconds must be in (0, 1e6]");
  }
  if (o.ode.order < 0 || o.ode.order > 40) {
    throw ovm::BadInput("--order must be in [0, 40], got " + std::to_string(o.ode.order));
  }
  if (!(o.ode.tol > 0 && o.ode.tol <= 1e-3)) throw ovm::BadInput("--tol must be in (0, 1e-3]");
}

}  // namespace

int main(int argc, char** argv) {
  ovm::ProofProgram program;
  program.name = "certify-flow";
  program.description =
      "Certify the deterministic dynamics of the paper (Section 3) for the scenario's initial "
      "condition or box of initial data (x0, y0 and any parameter may be boxes): the trajectory "
      "is enclosed by a validated Taylor integrator until it lies in a capture set around "
      "(x_inf, 0) that is proved forward invariant and attracting (T:absorbing), with "
      "P:decreasing, L:collision, L:upperinvariant, L:upperdriftright, L:bottombox, L:yinc, "
      "the xi' inequality and L:collision_avoid quantitatively, the structural identity, and "
      "the certified minimum gap min_gap. Writes OUT/flow.json, OUT/flow.md and the phase "
      "portrait (OUT/flow.png when gnuplot is installed).";
  ovm::FlowOptions options;
  FlowArgs args;
  program.add_options = [&](CLI::App& app) { add_flow_options(app, options, args); };
  program.validate = [&](const ovm::Scenario&) {
    apply_flow_words(args, options);
    validate_flow_ranges(options);
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::certify_flow(s, options); };
  program.write = ovm::write_flow;
  return ovm::proof_main(argc, argv, program);
}
