#!/bin/sh
# The 10 000-case touch-down sweep of the transport (issue 17's target: at most 10 minutes on
# this machine). Each case is the touch-down of models/transport/landing_sweep.mbd: 0.8 s of
# simulated time from release (DOP853 at rtol 1e-4, samples every 1 ms), the flexible airframe
# on its three gears at 120 kn; the design is a Latin hypercube of 10 000 cases over sink rate
# (0.5 to 3.05 m/s, the 10 ft/s of 14 CFR 25.473 as the top), centre-section mass and pitch.
# Run from the repository root:
#   cargo build --release && sh benches/landing_sweep_10k.sh       (MBDC=… and JOBS=… to choose)
# Not part of CI: it keeps both cores busy for minutes.
set -eu
MBDC=${MBDC:-target/release/mbdc}
CASES=${CASES:-10000}
root=$(pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/landings.mbd" <<MBD
use "$root/models/transport/transport.mbd" as aircraft

simulate touchdown on aircraft::Transport {
    ground_speed = 120 kn
    duration = 0.8 s
    rtol = 1e-4
    record every 1 ms
    set drop = 0.1 m + 0.02 m + 5.5 m * sin(pitch0) + 3.5 m * (1 - cos(pitch0))
}

sweep landings on touchdown {
    latin_hypercube = {
        samples = $CASES
        seed = 17
        sink_rate = uniform(0.5 m/s, 3.05 m/s)
        centre_mass = uniform(6923.6 kg, 40000 kg)
        pitch0 = uniform(2 deg, 8 deg)
    }
    results = {
        main_load = max(main_l.load)
        t_main_load = time_of_max(main_l.load)
        main_stroke = max(main_l.stroke)
        nose_down_rate = max(pitch_rate)
        cockpit_peak = max(cockpit_az)
    }
}
MBD
start=$(date +%s.%N)
"$MBDC" sweep "$dir/landings.mbd" -o "$dir/out" ${JOBS:+--jobs $JOBS} 2>&1 | sed 's/ -> .*//'
end=$(date +%s.%N)
echo "whole command: $(echo "$end - $start" | bc) s for $CASES cases"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
grep -c ',ok$' "$dir/out/landings.csv" | sed 's/^/cases ok: /'
cat "$dir/out/landings_envelope.csv"
