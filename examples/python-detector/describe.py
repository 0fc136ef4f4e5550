#!/usr/bin/env python3
"""A featbench descriptor in Python: ORB descriptors from Debian's python3-opencv.

featbench runs it once per image, with the keypoints it is to describe:

    python3 describe.py IMAGE KEYPOINTS OUT

KEYPOINTS is the .npz featbench wrote ("keypoints": N x 4 float32: x, y,
size, angle); OUT gets the keypoints ORB could describe, in its order, and
one 32-byte descriptor each ("descriptors": N x 32 uint8). featbench maps
each written keypoint back to the handed one at the same position, so
keypoints ORB drops near the border are simply left out.
"""
import math
import sys

import cv2
import numpy as np


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: describe.py IMAGE KEYPOINTS OUT")
    image, keypoints, out = sys.argv[1:]
    img = cv2.imread(image, cv2.IMREAD_GRAYSCALE)
    if img is None:
        sys.exit(f"describe.py: cannot read {image}")
    k = np.load(keypoints)["keypoints"]
    # ORB reads the keypoint's octave as its pyramid level: the level whose
    # 31 px patch matches the keypoint's size (as featbench's orb.opencv
    # descriptor does); upright when the keypoint has no orientation.
    kps = []
    for x, y, size, angle in k:
        level = int(min(7, max(0, round(math.log(max(1.0, size) / 31.0) / math.log(1.2)))))
        kps.append(cv2.KeyPoint(float(x), float(y), float(size), float(angle) if angle >= 0 else 0.0, 0, level))
    orb = cv2.ORB_create(nfeatures=max(1, len(kps)), scaleFactor=1.2, nlevels=8)
    kept, desc = orb.compute(img, kps)
    kept_xy = np.array([[p.pt[0], p.pt[1], p.size, p.angle] for p in kept], dtype=np.float32).reshape(-1, 4)
    if desc is None:
        desc = np.zeros((0, 32), dtype=np.uint8)
    with open(out, "wb") as f:
        np.savez(f, keypoints=kept_xy, descriptors=desc)


if __name__ == "__main__":
    main()
