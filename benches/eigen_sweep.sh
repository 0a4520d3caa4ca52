#!/bin/sh
# Eigenvalue sweeps on this machine: a 400-case `linearize` sweep of the damped spring-mass
# oscillator (stiffness × mass, one linear model and its eigenvalues per case), and the
# NREL 5-MW stability map (models/nrel5mw/nrel5mw.mbd: the 13-speed Campbell diagram of the
# flexible turbine at four pitch angles, 52 linear models of 58 states). The summary line of
# each says how a case's time splits: solving (the operating point, the linear model and its
# eigenvalues) and besides.
#   cargo build --release && sh benches/eigen_sweep.sh      (MBDC=path/to/mbdc to choose the binary)
set -e
MBDC=${MBDC:-target/release/mbdc}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/osc.mbd" <<'MBD'
model Oscillator {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param m = 1 kg
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k, c = 0.5 N*s/m }
    output travel = coordinate(slide)
}
linearize lin on Oscillator { }
sweep grid on lin {
    grid = { k = linspace(100 N/m, 1000 N/m, 20), m = linspace(1 kg, 2 kg, 20) }
    results = { f = frequency(1), zeta = damping(1), n = unstable }
}
MBD
for jobs in 1 2; do
    start=$(date +%s%N)
    "$MBDC" sweep "$dir/osc.mbd" -o "$dir/out$jobs" --jobs $jobs 2>&1 | sed 's/ -> .*//'
    end=$(date +%s%N)
    echo "oscillator, jobs=$jobs: whole command $(awk "BEGIN { print ($end - $start) / 1e9 }") s"
done
cmp "$dir/out1/grid.csv" "$dir/out2/grid.csv" && echo "tables of 1 and 2 threads identical"
start=$(date +%s%N)
"$MBDC" sweep models/nrel5mw/nrel5mw.mbd -o "$dir/map" --analysis stability_map 2>&1 | sed 's/ -> .*//'
end=$(date +%s%N)
echo "NREL 5-MW stability map: whole command $(awk "BEGIN { print ($end - $start) / 1e9 }") s"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
