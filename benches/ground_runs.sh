#!/usr/bin/env sh
# Wall time of the aircraft ground runs against simulated time (issue 5): the seed-000
# aircraft drop (models/changizi1986/aircraft2d.mbd, 1.5 s, 6 modes per wing) and the
# transport's 80 s taxi (models/transport/transport.mbd, target: at least 1000x faster than
# real time with the compiled back end). Prints the solve time mbdc reports ("in … s": the
# integration with its output sampling, not parsing, equation generation or rustc) and the
# ratio simulated/solve, best of 3 (the JIT library is compiled and cached by the first run).
# Run from the repository root: sh benches/ground_runs.sh
set -eu
cargo build --release -q
out=$(mktemp -d)
run() { # file analysis backend simulated_seconds
    best=999
    for i in 1 2 3 4; do
        s=$(./target/release/mbdc sim "$1" -o "$out" --analysis "$2" --backend "$3" 2>&1 | sed -n "s/^$2: simulated to t = .* s in \([0-9.]*\) s.*/\1/p")
        [ "$i" -gt 1 ] && best=$(echo "if ($s < $best) $s else $best" | bc)
    done
    echo "$2 ($3): solve ${best} s for $4 s simulated, ratio $(echo "scale=0; $4 / $best" | bc)x real time"
}
for b in interp jit; do
    run models/changizi1986/aircraft2d.mbd drop $b 1.5
    run models/transport/transport.mbd taxi $b 80
done
echo "taxi target: 1000x real time with jit"
rm -rf "$out"
