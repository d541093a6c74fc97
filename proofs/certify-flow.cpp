// certify-flow: the deterministic half of the paper (Section 3) for the scenario's initial data,
// a point or a box: T:absorbing, P:decreasing, L:collision, the boundary-region lemmas and
// L:collision_avoid quantitatively, with the certified minimum gap.
#include "ovm/certificates/flow.hpp"
#include "ovm/io/cli.hpp"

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
  std::string coords = "xy", bands = "on";
  program.add_options = [&](CLI::App& app) {
    app.add_option("--coordinates", coords,
                   "state of the integrator: xy (default) or xU (x and U = y + alpha x - "
                   "beta/x)");
    app.add_option("--bands", bands,
                   "on (default): cross the stiff near-collision phase by proved trapping bands "
                   "around the y-nullcline; off: the validated integrator alone");
    app.add_option("--t-max", options.t_max,
                   "give up (inconclusive) when not captured by this time (default 5000)");
    app.add_option("--max-pieces", options.max_pieces,
                   "split the box of initial data (and parameters) into at most this many pieces "
                   "(default 1024)");
    app.add_option("--max-seconds", options.max_seconds,
                   "give up (inconclusive) when the enclosure takes longer (default 600)");
    app.add_option("--order", options.ode.order,
                   "Taylor order of the validated integrator (0: from --tol; at most 40)");
    app.add_option("--tol", options.ode.tol, "local error target per step (default 1e-17)");
  };
  program.validate = [&](const ovm::Scenario&) {
    if (coords == "xy") {
      options.coordinates = ovm::FlowCoordinates::xy;
    } else if (coords == "xU") {
      options.coordinates = ovm::FlowCoordinates::xU;
    } else {
      throw ovm::BadInput("--coordinates must be xy or xU, got " + coords);
    }
    if (bands != "on" && bands != "off")
      throw ovm::BadInput("--bands must be on or off, got " + bands);
    options.bands = bands == "on";
    if (!(options.t_max > 0 && options.t_max <= 1e6)) {
      throw ovm::BadInput("--t-max must be in (0, 1e6]");
    }
    if (options.max_pieces < 1 || options.max_pieces > 1000000) {
      throw ovm::BadInput("--max-pieces must be in [1, 1000000]");
    }
    if (!(options.max_seconds > 0 && options.max_seconds <= 1e6)) {
      throw ovm::BadInput("--max-seconds must be in (0, 1e6]");
    }
    if (options.ode.order < 0 || options.ode.order > 40) {
      throw ovm::BadInput("--order must be in [0, 40], got " + std::to_string(options.ode.order));
    }
    if (!(options.ode.tol > 0 && options.ode.tol <= 1e-3)) {
      throw ovm::BadInput("--tol must be in (0, 1e-3]");
    }
  };
  program.run = [&](const ovm::Scenario& s) { return ovm::certify_flow(s, options); };
  program.write = ovm::write_flow;
  return ovm::proof_main(argc, argv, program);
}
