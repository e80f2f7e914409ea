// The --help text of every pzt command, in one table: what each command is for, how it
// relates to the others, and an example; the options explain themselves where they are
// registered (cmd_*.cpp).

#include <map>
#include <string>

#include <stdexcept>
#include "commands.hpp"

namespace pzt::cli {

const std::string& CommandHelp(const std::string& command) {
  static const std::map<std::string, std::string> help = {
      {"simulate",
       "Simulate the stage in open loop, feedforward, PID or hybrid control. Prints a JSON\n"
       "summary (indices, step metrics, tracking error); --out writes the trace as CSV with\n"
       "columns t_s, u_ref_V, u_V, x_m, h_m, hhat_m, e_V. Exit code 3 if the run diverged.\n"
       "--model bouc-wen-oscillator simulates the classical Bouc-Wen oscillator instead\n"
       "(docs/boucwen.md): force from --input-log or --signal [N], parameters from --plant\n"
       "(default: the Noel-Schoukens benchmark's), trace columns t_s, u_N, y_m, v_m_per_s, z_N."},
      {"reproduce",
       "Rerun the thesis experiments (open-loop, feedforward and hybrid triangles, the observer,\n"
       "the hybrid steps of tables 5.3/5.4) and print thesis beside pzt beside the difference."},
      {"identify",
       "Fit a model (default the piezo stage: Bouc-Wen, docs/model.md#the-stage) to logs of "
       "applied "
       "voltage "
       "and\n"
       "measured displacement by output-error least squares (Ceres, autodiff through the same\n"
       "kernel simulate runs). Prints the fit as JSON; --out writes it, and\n"
       "'pzt simulate --plant FIT.json' uses it as the plant.\n\n"
       "Identifiability: from voltage and displacement only m/k and b/k are identifiable, so k is\n"
       "fixed (3e5 N/m) unless you fix m or b instead; freeing all three is refused.\n"
       "Free by default: m b d alpha beta gamma, and per log: offset (sensor zero) and h0 (the\n"
       "hysteresis at the first sample). delay (output lag [s]) is fixed at 0 unless --free "
       "delay.\n\n"
       "Example (the PI P-885.91 data shipped in datasets/):\n"
       "  pzt identify datasets/piezo-pi-p885/Model_Vi_Do.dat --input-col 1 --output-col 5\n"
       "      --output-unit um --rate 200\n"
       "      --validate datasets/piezo-pi-p885/Test_Vi_Do_Di.cols1-5.dat\n"
       "      --out fit.json --report report/"},
      {"tune",
       "Tune the PID gains of the loop (default: hybrid thesis loop, 80 V step over [0, 1] s,\n"
       "no voltage limit) by minimising an index with a chosen tuner. Writes gains.json for\n"
       "'pzt simulate --gains'. Explicit --kp/--ki/--kd or --gains start the local tuners."},
      {"tune-thesis",
       "Rerun the thesis' tuning flow: its PSO (4 particles x 20 iterations, c1 = c2 = 1.4,\n"
       "inertia 0.9 -> 0.4) for IAE, ITAE, ISE, ITSE and ITSE+AE, beside tables 5.3 and 5.4,\n"
       "with the cost of the thesis' gains under our index; then which tuners beat the\n"
       "thesis' gains under the same scenario and bounds (--budget evaluations each)."},
      {"export",
       "Export tuned gains (gains.json of 'pzt tune') into a controller's config file, converted\n"
       "to the controller's displacement unit and discretised at its sample time. --verify runs\n"
       "the continuous plant under the exported discrete controller and compares it with the\n"
       "continuous design. --check FILE reads an exported file back and prints its gains, limits,\n"
       "anti-windup and derivative filter.\n"
       "The limits, anti-windup and observer come from the gains file; flags replace them.\n"
       "--verify runs the target's own law: ros2 = control_toolbox Pid + pid_controller, linuxcnc\n"
       "= pid.c, the others = pzt's discrete controller.\n"
       "A Prandtl-Ishlinskii model (gains tuned on a 'pzt identify --model pi' fit) feeds forward\n"
       "its inverse operator: json, yaml and c-header carry it; the other formats refuse its\n"
       "hybrid and feedforward modes (their laws have no place for it), --mode pid exports."},
      {"pipeline",
       "pzt's whole job on a stage log: identify the stage, tune its hybrid controller for the\n"
       "law it will run (the target's discrete law at --ts, zero-order hold, under the fit's\n"
       "sensor noise), check the deployed loop, export and verify the controller, and write\n"
       "DIR/report.md with plots and DIR/recipe.yaml (rerun it with --recipe). Each step runs\n"
       "the pzt command a user would run (in this process); the report lists those commands.\n"
       "Gates (docs/export.md#pzt-pipeline) refuse a result that must not be deployed: exit 3, no\n"
       "controller file, and report.md says why. Exit 2 for a user error."},
      {"bench",
       "Compare tuners on the PID objective the way COCO does: every (tuner, index, seed) run\n"
       "gets the same budget of objective evaluations; targets per index are the best cost of\n"
       "any run x (1 + 1e-1, 1e-2, 1e-3). Writes into --out: runs.csv (one row per run, a\n"
       "column per gain), histories.csv (a row per improvement of each run), summary.csv (median "
       "and IQR of the final cost, success rate and ERT per\n"
       "target, median wall time), report.md, designs.csv (margins, Ms, bandwidth and overshoot "
       "of\n"
       "every run's best point), convergence.png and ecdf.png. Rerunning into the\n"
       "same directory skips the recorded runs; --shard K/N runs a slice, and\n"
       "'pzt bench merge' combines slices. Local tuners start at a point drawn from the run's\n"
       "seed; population tuners use --threads inside each run; --jobs runs go at once."},
      {"bench merge",
       "Combine the directories of 'pzt bench --shard K/N' runs (same settings) into one\n"
       "report, exactly as one run of the whole sweep would give."},
  };
  const auto it = help.find(command);
  if (it == help.end()) throw std::logic_error("no help for pzt " + command);
  return it->second;
}

}  // namespace pzt::cli
