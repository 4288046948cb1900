#!/bin/sh
# Test 8's stop time (issue 16, item 7): RP40-J, RP40-NC and the general model on the
# regenerated Gray et al. (1999) rasters, under the three stop definitions that `repose run`
# records in run.csv (stop_time: kinetic energy below 0.1 % of its peak; stop_time_rest:
# every wet cell at rest; stop_time_front: front slower than 1 cm/s), against resolution
# and the reference plane's placement (theta, z0). Results: OUT/*/summary.csv.
# Usage: scripts/test8-stop-study.sh [OUT] (default out/test8-stop); REPOSE=path/to/repose.
set -eu
OUT=${1:-out/test8-stop}
R=${REPOSE:-repose}
T=${T_END:-4}
# Resolution: the scene's 335 x 101 grid, half and twice as fine.
$R sweep scenes/test8-gray99-rp40.ron --set t_end=$T \
  --vary correction=J,NC --vary cells=168x51,335x101,670x202 --out "$OUT/resolution"
# Placement of the reference plane: its slope and its height.
$R sweep scenes/test8-gray99-rp40.ron --set t_end=$T \
  --vary correction=J,NC --vary theta=-35,-40,-45 --out "$OUT/theta"
$R sweep scenes/test8-gray99-rp40.ron --set t_end=$T \
  --vary correction=J,NC --vary z0=1.1589,1.2589,1.3589 --out "$OUT/z0"
# Wet threshold of the rest and front definitions (a diagnostic only: the runs are equal).
$R sweep scenes/test8-gray99-rp40.ron --set t_end=$T \
  --vary correction=J,NC --vary wet_threshold=1e-6,1e-4,1e-3 --out "$OUT/wet"
# The general model on the raster's own cells (C = 1, and C = J).
$R sweep scenes/test8-gray99-general.ron --set t_end=$T \
  --vary correction=NC,J --out "$OUT/general"
for d in resolution theta z0 wet general; do $R collect "$OUT/$d"; done
