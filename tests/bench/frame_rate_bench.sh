#!/usr/bin/env bash
# Frame rate of the console's 3D view while it orbits a raw-scan-sized cloud (about 300 000 points, the
# built-in head sampled densely) with the whole UI drawn, 1280x800, beside Open3D 0.16's viewer on the same
# cloud, in one run on one X server (Xvfb; Mesa llvmpipe renders both). Target: >= 30 fps. While the view
# moves the console draws an even subsample of the points facing the eye, with wider splats, as many as keep a
# frame near 1/30 s (CloudView); all of them at rest.
#   tests/bench/frame_rate_bench.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
build=${1:-build/release}
frames=${2:-300}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'kill "$xvfb" 2>/dev/null || true; rm -rf "$work"' EXIT

"$build/tests/bench_cloud" "$work/head_300k.ply"
for n in $(seq 150 199); do
  [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ] || { display=":$n"; break; }
done
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
sleep 1
export DISPLAY=$display

orbit() {
  "$build/app/skinlaser" gui --no-sim --cloud "$work/head_300k.ply" --work "$work/sessions" --bench-orbit "$frames" "$@" |
    grep '^bench:' || echo "bench: failed"
}
ours=$(orbit --msaa 0)
ours_msaa=$(orbit --msaa 4)
peer=$(/usr/bin/python3 "$here/open3d_viewer_fps.py" "$work/head_300k.ply" "$frames" 1280x800 2>&1 | tail -1)
echo "skinlaser (no multisampling, the default) $ours"
echo "skinlaser --msaa 4                        $ours_msaa"
echo "$peer"
fps() { sed -nE 's/.*: ([0-9.]+) fps.*/\1/p' <<<"$1"; }
if [ -n "$(fps "$peer")" ] && [ -n "$(fps "$ours")" ]; then
  echo "frame rate ratio skinlaser / open3d: $(python3 -c "print(round($(fps "$ours") / $(fps "$peer"), 2))")" \
    "(--msaa 4: $(python3 -c "print(round($(fps "$ours_msaa") / $(fps "$peer"), 2))"))"
else
  echo "no ratio: a viewer did not report (Open3D needs python3-open3d: apt-get install python3-open3d)"
fi
