#include "tune_target.hpp"

#include <cmath>

#include "option_group.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt::cli {

void AddTargetOptions(CLI::App* c, TargetArgs* a) {
  const OptionGroup group(c, "Target (tune what will be deployed)");
  group.Plain("--target", a->target,
              "Tune the loop this export target runs: " + TargetNamesByLaw("= ") +
                  "; the stage under its discrete law at --ts with a zero-order hold. Default: "
                  "the continuous loop");
  group.Add("--ts", a->ts_s, "Target sample period [s]");
  group.Flag("--computation-delay", a->computation_delay,
             "The command of a sample is applied one sample later");
  group.Add("--ros-distro", a->ros_distro,
            "ros2 target: " + JoinNames(kRosDistroNames, ", ", " or "));
  group.Flag("--error-previous-target", a->error_previous_target,
             "linuxcnc target: pid's error against the previous command");
  group.Add("--tf", a->tf_s,
            "pzt target: discrete derivative filter Tf [s]; 0 = the loop's "
            "--derivative-filter, else Ts");
  group.Plain("--max-du-rms", a->max_du_rms_V_per_s,
              "Ringing limit: RMS of du/dt of the applied voltage after arrival [V/s]; "
              "above it the cost grows by --ringing-penalty x the relative excess");
  group.Plain("--max-ringing-pp", a->max_peak_to_peak_V,
              "Ringing limit: peak to peak of the applied voltage after arrival [V]; above it "
              "the cost grows by --ringing-penalty x the relative excess");
  group.Plain("--max-crossover", a->max_crossover_rad_per_s,
              "The deployed loop's gain crossover at most this [rad/s] (e.g. what the "
              "identification log supports), penalised as --min-phase-margin");
  group.Add("--derivative-noise", a->derivative_noise_V,
            "pzt target without --tf: choose Tf for every candidate so that the sensor "
            "noise (--sensor-noise) through the derivative adds at most this RMS [V] to "
            "the command; 0 = off");
  group.Add("--ringing-penalty", a->ringing_penalty, "Weight of the ringing penalty");
  group.Add("--sensor-noise", a->sensor_noise_m,
            "White measurement noise the law sees, RMS [m] per sample (the indices are of "
            "the true x); the same sequence for every candidate");
  group.Add("--sensor-quantum", a->sensor_quantum_m,
            "Quantisation step of the measurement [m] (ADC or encoder); 0 = none");
  group.Add("--sensor-seed", a->sensor_seed, "Seed of the measurement noise");
  AddInitialStateOption(c, &a->initial_state, group.name());
}

void AddInitialStateOption(CLI::App* c, std::string* initial_state, const std::string& group) {
  CLI::Option* o =
      c->add_option("--initial-state", *initial_state,
                    "The stage when the first command arrives: rest (at rest at 0 V, so the first "
                    "held voltage is a step from 0 V that the hysteresis takes) or first-command "
                    "(h = 0 at the first command, as the continuous design starts)")
          ->capture_default_str()
          ->check(CLI::IsMember({"rest", "first-command"}));
  if (!group.empty()) o->group(group);  // "" would hide it
}

}  // namespace pzt::cli
