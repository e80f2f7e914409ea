#!/usr/bin/env bash
# For each export target: the IAE under the target's own law of (a) the continuous design
# exported to it and (b) gains tuned for it (pzt tune --target), on the thesis stage, an 80 V
# step over 1 s, amplifier limits -30:150 V, Ts = 1e-4 s, the stage at rest at 0 V before the
# first command (and, for (a), from the first command as the continuous design starts).
# Prints the table of docs/export.md.
# Usage: bash scripts/export_targets.sh [BUDGET] [SEED]   (needs build/pzt; ~minutes of CPU)
set -euo pipefail
budget=${1:-300}; seed=${2:-1}
pzt=$(cd "$(dirname "$0")/.." && pwd)/build/pzt
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
common=(--tuner pso --index IAE --u-limit -30:150 --budget "$budget" --seed "$seed" --quiet)
"$pzt" tune "${common[@]}" --out "$dir/continuous.json" > /dev/null
iae() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); c=j['continuous']['IAE']; print('%.5g %.5g %.5g %s %s' % (c, c * (1 + j['sampling_degradation_pct'] / 100), j['discrete']['IAE'], j['applied_voltage_V'], round(j['ringing_after_arrival']['discrete']['du_rms_V_per_s'])))" "$1"; }
echo "| target | law | continuous loop IAE | continuous design under the law, from the first command: IAE | ... from rest: IAE, u range [V], ringing du_rms [V/s] | tuned for the target (from rest): IAE, u range, ringing |"
echo "|---|---|---|---|---|---|"
# target[:ros distro]; an export beyond --max-degradation exits 3 and still prints its record.
for entry in pzt ros2 ros2:humble linuxcnc; do
  target=${entry%%:*}; distro=${entry#*:}; [ "$distro" = "$entry" ] && distro=jazzy
  format=$target; [ "$target" = pzt ] && format=c-header
  name=$entry; law=$format; [ "$target" = ros2 ] && law="ros2 ($distro)"
  "$pzt" export --gains "$dir/continuous.json" --format "$format" --ros-distro "$distro" --ts 1e-4 \
    --verify --force --out "$dir/c.$name" > "$dir/c.$name.json" 2> /dev/null || [ $? -eq 3 ]
  "$pzt" tune "${common[@]}" --target "$target" --ros-distro "$distro" --ts 1e-4 \
    --out "$dir/$name.json" > /dev/null
  "$pzt" export --gains "$dir/$name.json" --format "$format" --ros-distro "$distro" --ts 1e-4 \
    --verify --force --out "$dir/t.$name" > "$dir/t.$name.json" 2> /dev/null || [ $? -eq 3 ]
  read -r jc jf jd ud rd <<< "$(iae "$dir/c.$name.json" | sed 's/, /,/')"
  read -r _ _ jt ut rt <<< "$(iae "$dir/t.$name.json" | sed 's/, /,/')"
  echo "| ${target} | $law | $jc | $jf | $jd, $ud, $rd | $jt, $ut, $rt |"
done
