// pzt reproduce: the thesis experiments (docs/model.md#the-thesis-numbers), thesis beside pzt.

#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "plot.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/table.hpp"
#include "pzt/thesis/thesis.hpp"

namespace pzt::cli {

namespace {

struct ReproduceArgs {
  std::string json_file, out_dir;
  double tolerance = IntegratorOptions{}.relative_tolerance;
};

nlohmann::json TriangleJson(const PublishedTriangle& t) {
  return {{"error_min_um", t.error_min_um},
          {"error_max_um", t.error_max_um},
          {"max_error_pct", t.max_error_pct}};
}

void Row(const std::string& quantity, double thesis, double ours, const char* unit) {
  std::printf("  %-34s %12.4f %12.4f %+11.4f  %s\n", quantity.c_str(), thesis, ours, ours - thesis,
              unit);
}

void PrintTable(const ThesisReproduction& r) {
  std::printf("%-36s %12s %12s %11s\n", "experiment / quantity", "thesis", "pzt", "pzt-thesis");
  std::printf("open-loop 80 V step\n");
  Row("initial error", kThesisOpenLoopStepInitialError_um, r.open_loop_step_initial_error_um, "um");
  auto triangle = [](const char* name, const PublishedTriangle& thesis,
                     const PublishedTriangle& ours) {
    std::printf("%s, 0-80-0 V triangle at 1 Hz, first period\n", name);
    Row("error min", thesis.error_min_um, ours.error_min_um, "um");
    Row("error max", thesis.error_max_um, ours.error_max_um, "um");
    Row("max |error| / (d 80 V)", thesis.max_error_pct, ours.max_error_pct, "%");
  };
  triangle("open loop", ThesisOpenLoopTriangle(), r.open_loop.errors);
  triangle("feedforward", ThesisFeedforwardTriangle(), r.feedforward.errors);
  triangle("hybrid (Kp 62.6, Ki 80, Kd 0.03)", ThesisHybridTriangle(), r.hybrid.errors);
  std::printf("observer, poles placed at -10, -11, -12 rad/s\n");
  const double thesis_poles[3] = {-10, -11, -12};
  for (int i = 0; i < 3; ++i)
    Row("eigenvalue " + std::to_string(i + 1), thesis_poles[i], r.observer.eigenvalues[i].real(),
        "rad/s");
  std::printf("  L = [%.6g, %.6g, %.6g]\n", r.observer.L[0], r.observer.L[1], r.observer.L[2]);
  std::printf("hybrid 80 V step over [0, 1] s, gains of thesis table 5.3 (metrics: table 5.4)\n");
  const auto& published = ThesisStepTable();
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    const auto& p = published[i];
    std::printf(" %s: Kp %.4f Ki %.4f Kd %.4f\n", IndexName(s.index).c_str(), s.gains.kp,
                s.gains.ki, s.gains.kd);
    Row("rise time 10-90 %", p.rise_time_ms, s.info.rise_time_s * 1e3, "ms");
    Row("rise time 0-90 %", p.rise_time_ms, s.info.rise_time_0_90_s * 1e3, "ms");
    Row("overshoot", p.overshoot_pct, s.info.overshoot_pct, "%");
    Row("settling time (2 %)", p.settling_time_ms, s.info.settling_time_s * 1e3, "ms");
    Row("steady-state error", p.steady_state_error_nm, s.steady_state_error_nm, "nm");
    std::printf("  %-34s IAE %.6g  ISE %.6g  ITAE %.6g  ITSE %.6g  ITSE+AE %.6g\n",
                "indices (e in V)", s.indices[IndexKind::kIAE], s.indices[IndexKind::kISE],
                s.indices[IndexKind::kITAE], s.indices[IndexKind::kITSE],
                s.indices.Get(IndexKind::kITSEPlusAE));
  }
  std::printf(
      "The thesis rise times match 0-90 %%; no reading reproduces every cell of table 5.4.\n"
      "See docs/model.md#the-thesis-numbers for the interpretation choices.\n");
}

nlohmann::json ToJson(const ThesisReproduction& r) {
  nlohmann::json j;
  j["open_loop_step"] = {{"initial_error_um", r.open_loop_step_initial_error_um},
                         {"thesis_initial_error_um", kThesisOpenLoopStepInitialError_um}};
  j["open_loop_triangle"] = TriangleJson(r.open_loop.errors);
  j["feedforward_triangle"] = TriangleJson(r.feedforward.errors);
  j["hybrid_triangle"] = TriangleJson(r.hybrid.errors);
  j["thesis"] = {{"open_loop_triangle", TriangleJson(ThesisOpenLoopTriangle())},
                 {"feedforward_triangle", TriangleJson(ThesisFeedforwardTriangle())},
                 {"hybrid_triangle", TriangleJson(ThesisHybridTriangle())}};
  nlohmann::json eig = nlohmann::json::array();
  for (const auto& e : r.observer.eigenvalues) eig.push_back(e.real());
  j["observer"] = {{"L", {r.observer.L[0], r.observer.L[1], r.observer.L[2]}},
                   {"eigenvalues", eig}};
  nlohmann::json steps = nlohmann::json::array();
  const auto& published = ThesisStepTable();
  for (size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    const auto& p = published[i];
    nlohmann::json row = {{"index", IndexName(s.index)},
                          {"Kp", s.gains.kp},
                          {"Ki", s.gains.ki},
                          {"Kd", s.gains.kd},
                          {"rise_time_ms", s.info.rise_time_s * 1e3},
                          {"rise_time_0_90_ms", s.info.rise_time_0_90_s * 1e3},
                          {"overshoot_pct", s.info.overshoot_pct},
                          {"settling_time_ms", s.info.settling_time_s * 1e3},
                          {"steady_state_error_nm", s.steady_state_error_nm},
                          {"thesis",
                           {{"rise_time_ms", p.rise_time_ms},
                            {"overshoot_pct", p.overshoot_pct},
                            {"settling_time_ms", p.settling_time_ms},
                            {"steady_state_error_nm", p.steady_state_error_nm}}}};
    const nlohmann::json indices = IndicesToJson(s.indices);
    for (auto it = indices.begin(); it != indices.end(); ++it) row[it.key()] = it.value();
    steps.push_back(row);
  }
  j["step"] = steps;
  return j;
}

Series Scaled(const std::string& title, const std::vector<double>& x, double sx,
              const std::vector<double>& y, double sy) {
  Series s{title, x, y};
  for (auto& v : s.x) v *= sx;
  for (auto& v : s.y) v *= sy;
  return s;
}

void WritePlots(const ThesisReproduction& r, const std::string& dir) {
  const double d = StageParams{}.d_m_per_V;
  const std::pair<const char*, const TriangleResult*> modes[] = {
      {"open loop", &r.open_loop}, {"feedforward", &r.feedforward}, {"hybrid", &r.hybrid}};
  std::vector<Panel> responses, errors, loops;
  for (const auto& [name, tri] : modes) {
    const Trace& t = tri->trace;
    std::vector<double> ref(t.size()), err(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      ref[i] = d * t.u_ref_V[i];
      err[i] = ref[i] - t.x_m[i];
    }
    responses.push_back(
        {std::string(name) + ": triangle response",
         "t [s]",
         "displacement [um]",
         {Scaled("reference d u_ref", t.t_s, 1, ref, 1e6), Scaled("x", t.t_s, 1, t.x_m, 1e6)}});
    errors.push_back({std::string(name) + ": tracking error",
                      "t [s]",
                      "r - x [um]",
                      {Scaled("error", t.t_s, 1, err, 1e6)}});
    loops.push_back({std::string(name) + ": hysteresis loop",
                     "u_ref [V]",
                     "x [um]",
                     {Scaled("x against u_ref", t.u_ref_V, 1, t.x_m, 1e6)}});
  }
  WritePng(dir + "/triangle_responses.png", responses);
  WritePng(dir + "/triangle_errors.png", errors);
  WritePng(dir + "/hysteresis_loops.png", loops, 3, 1200, 400);

  auto open_loop_loop = [&](double amplitude, double frequency) {
    LoopSpec<double> spec;
    spec.controller.mode = LoopMode::kOpenLoop;
    spec.reference = std::make_shared<TriangleSignal>(amplitude, frequency);
    spec = PrepareLoopSpec(spec);
    SimulationOptions sim;
    sim.t_end_s = 1.0 / frequency;
    sim.output.interval_s = sim.t_end_s / 2000.0;
    Trace t;
    SimulateTrace(spec, sim, &t);
    return t;
  };
  Panel by_amplitude{"Open-loop loops at 1 Hz (thesis fig. 4.11)", "u [V]", "x [um]", {}};
  for (double a : {60.0, 80.0, 100.0, 120.0}) {
    const Trace t = open_loop_loop(a, 1.0);
    by_amplitude.series.push_back(Scaled(std::to_string(int(a)) + " V", t.u_ref_V, 1, t.x_m, 1e6));
  }
  Panel by_frequency{"Open-loop loops at 80 V (thesis fig. 4.12)", "u [V]", "x [um]", {}};
  for (double f : {1.0, 2.0, 10.0, 100.0}) {
    const Trace t = open_loop_loop(80.0, f);
    by_frequency.series.push_back(Scaled(std::to_string(int(f)) + " Hz", t.u_ref_V, 1, t.x_m, 1e6));
  }
  WritePng(dir + "/loops_amplitude.png", {by_amplitude});
  WritePng(dir + "/loops_frequency.png", {by_frequency});

  Panel steps{"Hybrid 80 V step, gains of thesis table 5.3 (first 10 ms)", "t [ms]", "x [um]", {}};
  for (const auto& s : r.steps) {
    Series series{IndexName(s.index), {}, {}};
    for (size_t i = 0; i < s.trace.size() && s.trace.t_s[i] <= 0.01; ++i) {
      series.x.push_back(s.trace.t_s[i] * 1e3);
      series.y.push_back(s.trace.x_m[i] * 1e6);
    }
    steps.series.push_back(series);
  }
  WritePng(dir + "/step_responses.png", {steps});
}

void Run(const ReproduceArgs& a) {
  if (!a.out_dir.empty() && !GnuplotAvailable())
    throw InvalidArgument("--out needs gnuplot for the plots (apt-get install gnuplot-nox)");
  if (!a.out_dir.empty()) CreateOutputDirectory(a.out_dir, "--out");
  ReproduceOptions options;
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance = a.tolerance;
  options.integrator.Validate();
  const ThesisReproduction r = ReproduceThesis(options);
  PrintTable(r);
  const nlohmann::json j = ToJson(r);
  if (!a.json_file.empty()) WriteJsonFile(a.json_file, j);
  if (!a.out_dir.empty()) {
    WritePlots(r, a.out_dir);
    WriteJsonFile(a.out_dir + "/reproduce.json", j);
    std::printf("plots and reproduce.json written to %s\n", a.out_dir.c_str());
  }
}

}  // namespace

void RegisterReproduce(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* c = app.add_subcommand("reproduce", CommandHelp("reproduce"));
  c->add_option("--json", args->json_file, "Write the results as JSON to this file");
  c->add_option("--out", args->out_dir,
                "Write PNG plots (gnuplot) and reproduce.json into this directory");
  c->add_option("--tolerance", args->tolerance, "Integrator tolerance")->capture_default_str();
  SetAction(c, [args] { Run(*args); });
}

}  // namespace pzt::cli
