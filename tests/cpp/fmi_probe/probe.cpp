// fmi_probe: the FMI layer's test FMU (not shipped). A first-order lag
//   dx/dt = (k u - x) / tau,   y = x + k u   (y feeds through from u, x does not),
// stepped exactly or by explicit Euler with `substeps` sub-steps. Its parameters exercise
// every kind of variable the layer handles, and its error paths: tau <= 0 or substeps < 1
// -> Error at fmi2ExitInitializationMode; a step past discard_after -> Discard; a step past
// fatal_after -> an exception that is no std::exception (the layer's Fatal path); an Euler
// sub-step longer than tau -> a warning.
#include <algorithm>
#include <cmath>

#include "freefloat/fmi/declarer.hpp"
#include "freefloat/fmi/registration.hpp"

namespace {

using namespace ff::fmi;

struct ProbeState {
  double tau = 0.5;  // s
  double k = 2.0;    // gain, tunable
  double x0 = 0.0;
  double discardAfter = 0;  // s, 0 = never
  double fatalAfter = 0;    // s, 0 = never
  int method = 1;           // enumeration Method: 1 exact, 2 euler
  int substeps = 1;
  int clip = 0;    // Boolean: clip x to [-1, 1]
  double u = 0.0;  // input
  double x = 0.0;  // outputs
  double y = 0.0;
  int steps = 0;
};

class ProbeModel : public ModelT<ProbeState> {
 public:
  void exitInitialization(Context& ctx) override {
    if (!(s.tau > 0)) throw Error("parameter tau = " + std::to_string(s.tau) + " must be > 0");
    if (s.substeps < 1) throw Error("parameter substeps must be >= 1");
    s.x = s.x0;
    s.steps = 0;
    ctx.info("initial state x = " + std::to_string(s.x));
  }

  void doStep(Context& ctx, double t, double h) override {
    if (s.discardAfter > 0 && t + h > s.discardAfter)
      throw Discard("step to " + std::to_string(t + h) + " passes discard_after", t);
    if (s.fatalAfter > 0 && t + h > s.fatalAfter) throw 42;  // not a std::exception
    const double dt = h / s.substeps;
    if (s.method == 2 && dt > s.tau) ctx.warning("Euler sub-step longer than tau");
    for (int i = 0; i < s.substeps; ++i) {
      if (s.method == 1)
        s.x = s.k * s.u + (s.x - s.k * s.u) * std::exp(-dt / s.tau);  // exact for constant u
      else
        s.x += dt * (s.k * s.u - s.x) / s.tau;
      if (s.clip) s.x = std::clamp(s.x, -1.0, 1.0);
    }
    ++s.steps;
  }

  void updateOutputs(Context&) override { s.y = s.x + s.k * s.u; }
};

ModelDescription describeProbe() {
  ModelDescription md;
  md.modelName = "fmi_probe";
  md.description = "Test FMU of the FreeFloat FMI layer: a first-order lag";
  md.defaultExperiment = {0.0, 10.0, 0.01, 0.0};
  using S = ProbeState;
  using V = Variability;
  Declarer<S> d(md);
  d.enumType({"Method",
              "Integration method",
              {{"exact", "exact for constant input"}, {"euler", "explicit Euler"}}});
  d.real("tau", &S::tau).parameter().unit("s").description("Time constant").start(0.5);
  d.real("k", &S::k).parameter().variability(V::Tunable).description("Gain").start(2.0);
  d.real("x0", &S::x0).parameter().unit("m").description("Initial state").start(0.0);
  d.real("discard_after", &S::discardAfter)
      .parameter()
      .unit("s")
      .description("A step ending after this time is discarded (0: never)")
      .start(0.0);
  d.real("fatal_after", &S::fatalAfter)
      .parameter()
      .unit("s")
      .description("A step ending after this time throws a non-standard exception (0: never)")
      .start(0.0);
  d.enumeration("method", &S::method, "Method")
      .parameter()
      .description("Integration method")
      .start(1);
  d.integer("substeps", &S::substeps).parameter().description("Sub-steps per step").start(1);
  d.boolean("clip", &S::clip).parameter().description("Clip x to [-1, 1]").start(0.0);
  d.real("u", &S::u).input().unit("m").description("Input").start(0.0);
  d.real("x", &S::x).output().unit("m").description("State");
  d.real("y", &S::y).output().unit("m").description("x + k u");
  d.integer("steps", &S::steps).output().variability(V::Discrete).description("Completed steps");
  d.feedthrough("y", {"u"});
  return md;
}

}  // namespace

FF_FMI_REGISTER_MODEL(ProbeModel, describeProbe)
