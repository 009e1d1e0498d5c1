// The Table 4 closed loop as one C++ program, without the FMI layer: the models of plant,
// controller, adaptation, trajectory and sensor (the very classes inside the FMUs, compiled with
// FF_FMI_REGISTER_AS) called directly, values moved between their State structs by pointer,
// in the order of our master's schedule (Gauss-Seidel from the declared feedthrough):
//
//   plant outputs, adaptation ahat, trajectory ref -> controller -> plant qdd_cmd
//   -> plant ee.acc, ft.wrench -> sensor -> adaptation; record e_p; doStep of every model.
//
// No fmi2* call, no value-reference lookup, no state machine, no Python: what is left is the
// cost of the physics and the laws. bench/bench_master.py compares it with the co-simulation,
// tests/py/test_monolithic.py checks that both give the same RMS error (chapter eq. 28).
//
//   monolithic [--law none|gradient|composite] [--stop 20] [--step 0.001] [--runs 1]
//
// Prints one line per run: law, macro steps, wall time of the stepping loop (s), RMS (m).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <freefloat/fmi/hosted.hpp>
#include <freefloat/fmi/model.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

FF_FMI_HOSTED(plant)
FF_FMI_HOSTED(controller)
FF_FMI_HOSTED(adaptation)
FF_FMI_HOSTED(trajectory)
FF_FMI_HOSTED(sensor)

namespace {

using ff::fmi::Hosted;

/// A connection: n contiguous doubles copied from one State to another.
struct Link {
  const double* src;
  double* dst;
  int n;
  void move() const { std::memcpy(dst, src, sizeof(double) * n); }
};

Link link(Hosted& from, const char* out, Hosted& to, const char* in) {
  int n = 0, m = 0;
  const double* src = from.real(out, &n);
  double* dst = to.real(in, &m);
  if (n != m)
    throw std::runtime_error(std::string(out) + " has " + std::to_string(n) + " elements, " + in +
                             " " + std::to_string(m));
  return {src, dst, n};
}

struct Run {
  long steps = 0;
  double wall = 0.0;
  double rms = 0.0;
};

int lawNumber(const std::string& law) {
  if (law == "none") return 0;
  if (law == "gradient") return 1;
  if (law == "composite") return 2;
  throw std::runtime_error("--law " + law + ": expected none, gradient or composite");
}

Run runOnce(int law, double t0, double h, long n) {
  namespace reg = ff::fmi::registry;
  Hosted plant("plant", reg::plant::description(), reg::plant::create());
  Hosted controller("controller", reg::controller::description(), reg::controller::create());
  Hosted adaptation("adaptation", reg::adaptation::description(), reg::adaptation::create());
  Hosted trajectory("trajectory", reg::trajectory::description(), reg::trajectory::create());
  Hosted sensor("sensor", reg::sensor::description(), reg::sensor::create());
  adaptation.setInteger("law", law);
  Hosted* all[] = {&plant, &controller, &adaptation, &trajectory, &sensor};  // the SSD's order

  // The connections of SystemStructure.ssd, in the stages of the master's schedule.
  const std::vector<Link> toController = {link(plant, "q", controller, "q"),
                                          link(plant, "qd", controller, "qd"),
                                          link(plant, "ee.r", controller, "ee.r"),
                                          link(plant, "ee.quat", controller, "ee.quat"),
                                          link(plant, "ee.twist", controller, "ee.twist"),
                                          link(adaptation, "ahat", controller, "ahat"),
                                          link(trajectory, "ref.r", controller, "ref.r"),
                                          link(trajectory, "ref.quat", controller, "ref.quat"),
                                          link(trajectory, "ref.twist", controller, "ref.twist"),
                                          link(trajectory, "ref.acc", controller, "ref.acc")};
  const Link toPlant = link(controller, "qdd_cmd", plant, "qdd_cmd");
  const std::vector<Link> toSensor = {link(plant, "ee.twist", sensor, "true.ee.twist"),
                                      link(plant, "ee.acc", sensor, "true.ee.acc"),
                                      link(plant, "ft.wrench", sensor, "true.ft.wrench")};
  const std::vector<Link> toAdaptation = {link(sensor, "ee.twist", adaptation, "ee.twist"),
                                          link(sensor, "ee.acc", adaptation, "ee.acc"),
                                          link(controller, "eta", adaptation, "eta"),
                                          link(controller, "deta", adaptation, "deta"),
                                          link(controller, "s", adaptation, "s"),
                                          link(sensor, "ft.wrench", adaptation, "ft.wrench")};
  const double* ep = controller.real("e_p", nullptr);

  const auto propagate = [&] {
    plant.model().updateOutputs(plant);
    adaptation.model().updateOutputs(adaptation);
    trajectory.model().updateOutputs(trajectory);
    for (const Link& l : toController) l.move();
    controller.model().updateOutputs(controller);
    toPlant.move();
    plant.model().updateOutputs(plant);  // ee.acc and ft.wrench feel the new qdd_cmd
    for (const Link& l : toSensor) l.move();
    sensor.model().updateOutputs(sensor);
    for (const Link& l : toAdaptation) l.move();
  };

  for (Hosted* m : all) m->model().enterInitialization(*m, t0);
  for (Hosted* m : all) m->model().exitInitialization(*m);
  propagate();  // the initialization mode's propagation, as the master does it

  double sum = 0.0;
  const auto begin = std::chrono::steady_clock::now();
  for (long k = 0; k <= n; ++k) {
    const double t = t0 + static_cast<double>(k) * h;  // never accumulated
    propagate();
    sum += ep[0] * ep[0] + ep[1] * ep[1] + ep[2] * ep[2];
    if (k < n)
      for (Hosted* m : all) m->model().doStep(*m, t, h);
  }
  const auto end = std::chrono::steady_clock::now();
  Run r;
  r.steps = n;
  r.wall = std::chrono::duration<double>(end - begin).count();
  r.rms = std::sqrt(sum / static_cast<double>(n + 1));  // chapter eq. (28) over n + 1 points
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string law = "gradient";
  double stop = 20.0, step = 1e-3;
  int runs = 1;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) throw std::runtime_error("option " + a + " needs a value");
      const std::string v = argv[++i];
      if (a == "--law")
        law = v;
      else if (a == "--stop")
        stop = std::stod(v);
      else if (a == "--step")
        step = std::stod(v);
      else if (a == "--runs")
        runs = std::stoi(v);
      else
        throw std::runtime_error("unknown option " + a);
    }
    const long n = std::lround(stop / step);
    if (!(step > 0.0) || n < 1 || runs < 1)
      throw std::runtime_error("need --step > 0, --stop >= --step and --runs >= 1");
    const int lawId = lawNumber(law);
    for (int r = 0; r < runs; ++r) {
      const Run run = runOnce(lawId, 0.0, step, n);
      std::printf("law=%s steps=%ld wall=%.6f rms=%.17g\n", law.c_str(), run.steps, run.wall,
                  run.rms);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "monolithic: %s\n", e.what());
    return 1;
  }
  return 0;
}
