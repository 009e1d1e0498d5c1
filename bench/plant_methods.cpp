// Method study of the plant in acceleration mode (fmu/plant/README.md, "Integration"): the
// plant's own model class, run with each candidate SUNDIALS integrator over the 20 s input
// profile of tests/py/test_plant_acceleration.py, against a reference run of a far finer one.
//
//   plant_methods [--stop 20] [--runs 3]
//
// Columns: method, tolerance or steps per 1 ms, largest base position and attitude error over
// the run, RHS evaluations per step, microseconds per step of doStep + the outputs (the work of
// fmi2DoStep and the two fmi2GetReal of a master's step, without the FMI layer), in process
// CPU time, best of runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <freefloat/fmi/hosted.hpp>
#include <memory>
#include <string>
#include <vector>

#include "plant_model.hpp"

FF_FMI_HOSTED(plant)

namespace {

using ff::fmi::Hosted;
using ff::plant::CvodeIntegrator;
using ff::plant::ErkIntegrator;
using ff::plant::Integrator;
using ff::plant::PlantState;

constexpr double kH = 1e-3;

struct Method {
  std::string name;
  std::string setting;
  ff::plant::PlantModel::IntegratorFactory make;
};

Method cvode(double tol) {
  char text[32];
  std::snprintf(text, sizeof text, "rtol = atol = %.0e", tol);
  return {"CVODE Adams", text, [tol](const PlantState& s) -> std::unique_ptr<Integrator> {
            (void)s;
            return std::make_unique<CvodeIntegrator>(13, CvodeIntegrator::Method::Adams, tol, tol,
                                                     200000);
          }};
}

Method erk(const std::string& table, int substeps) {
  const std::string setting = std::to_string(substeps) + (substeps == 1 ? " step" : " steps");
  return {
      table.substr(7), setting, [table, substeps](const PlantState&) {
        return std::unique_ptr<Integrator>(std::make_unique<ErkIntegrator>(13, table, substeps));
      }};
}

struct Trace {
  std::vector<double> pose;  // per point: base position (3), quaternion (4)
  double usPerStep = 0.0;
  double rhsPerStep = 0.0;
};

/// The input profile of tests/py/plant_harness.py smooth_rates (a deliberate copy):
/// qdd_i = a w_i cos(w_i t), w_i = 0.5 + 0.1 i, a = 0.1.
void smoothAcceleration(double t, double* qdd) {
  for (int i = 0; i < 7; ++i) {
    const double w = 0.5 + 0.1 * i;
    qdd[i] = 0.1 * w * std::cos(w * t);
  }
}

Trace run(const Method& m, long n) {
  namespace reg = ff::fmi::registry;
  Hosted plant("plant", reg::plant::description(), reg::plant::create());
  auto& model = dynamic_cast<ff::plant::PlantModel&>(plant.model());
  model.setIntegratorFactory(m.make);
  auto& s = *static_cast<PlantState*>(model.state());
  model.enterInitialization(plant, 0.0);
  model.exitInitialization(plant);
  model.updateOutputs(plant);
  Trace tr;
  tr.pose.reserve(7 * (n + 1));
  const auto record = [&] {
    tr.pose.insert(tr.pose.end(), s.baseR, s.baseR + 3);
    tr.pose.insert(tr.pose.end(), s.baseQuat, s.baseQuat + 4);
  };
  record();
  // Process CPU time, not wall time: the figure of the work on a machine shared with others.
  const std::clock_t begin = std::clock();
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * kH;
    smoothAcceleration(t, s.qddCmd);
    model.updateOutputs(plant);  // the master's second get: ee.acc, ft.wrench after the input
    model.doStep(plant, t, kH);
    model.updateOutputs(plant);  // its first get of the next point
    record();
  }
  const std::clock_t end = std::clock();
  tr.usPerStep = 1e6 * static_cast<double>(end - begin) / CLOCKS_PER_SEC / static_cast<double>(n);
  tr.rhsPerStep = static_cast<double>(s.rhsEvals) / n;
  return tr;
}

/// Largest position difference and largest rotation angle between two traces.
void compare(const Trace& a, const Trace& b, double* dp, double* angle) {
  *dp = *angle = 0.0;
  for (std::size_t k = 0; k + 7 <= a.pose.size(); k += 7) {
    for (int i = 0; i < 3; ++i) *dp = std::max(*dp, std::abs(a.pose[k + i] - b.pose[k + i]));
    double dot = 0.0;
    for (int i = 3; i < 7; ++i) dot += a.pose[k + i] * b.pose[k + i];
    // Angle of the relative rotation: 2 asin(|vec part|); from the dot product accurately.
    double vec2 = 0.0;
    for (int i = 3; i < 7; ++i) {
      const double d = a.pose[k + i] - (dot < 0 ? -b.pose[k + i] : b.pose[k + i]);
      vec2 += d * d;
    }
    *angle = std::max(*angle, 2.0 * std::sqrt(vec2));  // |q_a - q_b| ~ angle / 2 for small ones
  }
}

}  // namespace

int main(int argc, char** argv) {
  double stop = 20.0;
  int runs = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--stop") stop = std::stod(argv[i + 1]);
    if (a == "--runs") runs = std::stoi(argv[i + 1]);
  }
  const long n = std::lround(stop / kH);
  try {
    const Trace ref = run(erk("ARKODE_VERNER_8_5_6", 16), n);
    std::printf(
        "plant, acceleration mode, %g s of the smooth profile, 1 ms steps; reference: "
        "Verner 8-5-6 ERK, 16 steps per 1 ms\n",
        stop);
    std::printf("%-22s %-22s %12s %12s %10s %12s\n", "method", "tolerance / step", "base pos [m]",
                "attitude", "RHS/step", "cpu us/step");
    const std::vector<Method> methods = {
        cvode(1e-13),
        cvode(1e-12),
        cvode(1e-10),
        erk("ARKODE_HEUN_EULER_2_1_2", 1),
        erk("ARKODE_BOGACKI_SHAMPINE_4_2_3", 1),
        erk("ARKODE_ZONNEVELD_5_3_4", 1),
        erk("ARKODE_DORMAND_PRINCE_7_4_5", 1),
        erk("ARKODE_VERNER_8_5_6", 1),
    };
    for (const Method& m : methods) {
      Trace best;
      for (int r = 0; r < runs; ++r) {
        Trace t = run(m, n);
        if (r == 0 || t.usPerStep < best.usPerStep) best = std::move(t);
      }
      double dp = 0.0, angle = 0.0;
      compare(best, ref, &dp, &angle);
      std::printf("%-22s %-22s %12.1e %12.1e %10.1f %12.2f\n", m.name.c_str(), m.setting.c_str(),
                  dp, angle, best.rhsPerStep, best.usPerStep);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plant_methods: %s\n", e.what());
    return 1;
  }
  return 0;
}
