#!/usr/bin/env bash
# Set-up, build, then the most complete job Swirl can do today:
#   1. the matrix pencil on a wing-tip response (two decaying modes, 8.5 Hz bending-torsion at
#      1.2 % damping and 13.8 Hz in-plane at 2 %, with 40 dB of seeded measurement noise), the way
#      a flutter sweep reads every time history;
#   2. the default wing-propeller case checked and resolved, as every command does first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
swirl=build/coupling/swirl
out=out/demo
mkdir -p "$out"

awk 'BEGIN {
  srand(1); pi = 3.141592653589793; dt = 0.002;
  w1 = 2*pi*8.5; z1 = 0.012; w2 = 2*pi*13.8; z2 = 0.02;
  print "time_s,tip_heave_m,tip_pitch_rad";
  for (k = 0; k < 1000; k++) {
    t = k*dt;
    h = 0.05*exp(-z1*w1*t)*cos(w1*sqrt(1-z1*z1)*t) + 0.01*exp(-z2*w2*t)*cos(w2*sqrt(1-z2*z2)*t + 1.0);
    p = 0.02*exp(-z1*w1*t)*cos(w1*sqrt(1-z1*z1)*t - 0.6);
    # 40 dB noise: rms(noise) = rms(signal) / 100, Box-Muller from the seeded generator
    n1 = sqrt(-2*log(1-rand()))*cos(2*pi*rand()); n2 = sqrt(-2*log(1-rand()))*cos(2*pi*rand());
    printf "%.6f,%.9e,%.9e\n", t, h + 0.00025*n1, p + 0.0001*n2;
  }
}' > "$out/response.csv"

echo "== swirl mpe $out/response.csv --column tip_heave_m --column tip_pitch_rad --modes 2"
echo "   (reference: 8.5 Hz at zeta 0.012, 13.8 Hz at zeta 0.020)"
"$swirl" mpe "$out/response.csv" --column tip_heave_m --column tip_pitch_rad --modes 2

if [ -f examples/wing_propeller.yaml ]; then
  echo
  echo "== swirl check examples/wing_propeller.yaml (resolved case, every default filled in)"
  "$swirl" check examples/wing_propeller.yaml > "$out/wing_propeller.resolved.json"
  echo "   written to $out/wing_propeller.resolved.json"
fi
