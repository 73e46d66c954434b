#!/usr/bin/python3
"""Frame rate of Open3D's viewer (the legacy GLFW Visualizer of python3-open3d 0.16) orbiting a cloud,
the peer figure of `skinlaser gui --bench-orbit`: the same cloud, window size, frame count and warm-up.
Each frame turns the view, handles events and renders (update_renderer swaps the buffers).

    open3d_viewer_fps.py CLOUD.ply FRAMES [WIDTHxHEIGHT]
"""
import statistics
import sys
import time

import open3d as o3d


def main():
    path, frames = sys.argv[1], int(sys.argv[2])
    width, height = (int(v) for v in (sys.argv[3] if len(sys.argv) > 3 else "1280x800").split("x"))
    cloud = o3d.io.read_point_cloud(path)
    vis = o3d.visualization.Visualizer()
    if not vis.create_window(window_name="open3d", width=width, height=height):
        sys.exit("open3d: cannot open a window (no display?)")
    vis.add_geometry(cloud)
    control = vis.get_view_control()
    times = []
    previous = time.perf_counter()
    for frame in range(10 + frames):
        control.rotate(5.8, 0.0)  # about one degree per frame at the default 0.003 deg per pixel step
        vis.poll_events()
        vis.update_renderer()
        now = time.perf_counter()
        if frame >= 10:
            times.append(now - previous)
        previous = now
    vis.destroy_window()
    times.sort()
    print("open3d: %d frames at %dx%d, %d points: %.1f fps, median %.2f ms, p95 %.2f ms"
          % (len(times), width, height, len(cloud.points), len(times) / sum(times),
             1e3 * statistics.median(times), 1e3 * times[int(0.95 * (len(times) - 1))]))


if __name__ == "__main__":
    main()
