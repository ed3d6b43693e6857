"""Lift every labelled rectangle (cpos + cneg) of 6 sim_v5 images, each image's rectangles on
one depth image, with the lifting module named by argv[1] ('new': this tree's DepthSurface,
computed once per image; 'old': 584e63e's lift, which recomputed the image's points and
normals for every rectangle, loaded from a worktree at /tmp/old_wt).

Run (2-core AMD EPYC, 2026-12-17), after `git worktree add /tmp/old_wt 584e63e`, with
/tmp/bench_ids.txt the first 6 images of data/sim_v5_test_dense40/relabel.json:

    farm-bench -n 5 --warmup 1 --timeout 300 \
        --vs '.venv/bin/python scripts/results/scale/lifting_surface_bench.py old' \
        -- .venv/bin/python scripts/results/scale/lifting_surface_bench.py new

Output in lifting_surface_bench.txt.
"""
import importlib.util
import sys

import cv2
import numpy as np

from simgrasp.camera_model import CameraIntrinsics
from simgrasp.data.cornell import read_rectangles, sample_stem

T = np.eye(4)
T[:3, :3] = [[0, -1, 0], [-0.5, 0, -0.866], [0.866, 0, -0.5]]  # a camera 60 deg down
intrinsics = CameraIntrinsics.from_fovy(320, 320, 20.0)
images = "/work/main/data/sim_v5_test_dense40/images"
ids = [int(line) for line in open("/tmp/bench_ids.txt")]
if sys.argv[1] == "old":
    spec = importlib.util.spec_from_file_location("old_lifting", "/tmp/old_wt/simgrasp/grasp/lifting.py")
    old = importlib.util.module_from_spec(spec)
    sys.modules["old_lifting"] = old
    spec.loader.exec_module(old)
n = 0
for i in ids:
    depth = cv2.imread(f"{images}/{sample_stem(i)}d.tiff", cv2.IMREAD_UNCHANGED)
    rects = np.concatenate([read_rectangles(f"{images}/{sample_stem(i)}{k}.txt") for k in ("cpos", "cneg")])
    if sys.argv[1] == "old":
        lift = lambda r: old.robot_grasp(r, depth, intrinsics, T)
    else:
        from simgrasp.grasp.lifting import DepthSurface, robot_grasp
        surface = DepthSurface.of(depth, intrinsics)
        lift = lambda r: robot_grasp(r, surface, T)
    for r in rects:
        lift(r)
        n += 1
print(n, "rectangles lifted")
