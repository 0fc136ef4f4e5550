#!/usr/bin/env python3
"""A featbench detector in Python: ORB from Debian's python3-opencv.

featbench runs it once per image (README: "External commands"):

    python3 detect.py IMAGE OUT [--nfeatures N]

IMAGE is the 8-bit gray PNG featbench wrote; OUT is the .npz to write, the
layout featbench's npz reader takes: "keypoints" (N x 4 float32: x, y, size,
angle in degrees, OpenCV's conventions) and "scores" (N float32: the
response). The ORB parameters are those of featbench's `orb.opencv`, so both
find the same keypoints (tests/test_external_commands.cpp checks it).
"""
import argparse
import sys

import cv2
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("image")
    ap.add_argument("out")
    ap.add_argument("--nfeatures", type=int, default=1000)
    args = ap.parse_args()

    img = cv2.imread(args.image, cv2.IMREAD_GRAYSCALE)
    if img is None:
        sys.exit(f"detect.py: cannot read {args.image}")
    orb = cv2.ORB_create(nfeatures=args.nfeatures, scaleFactor=1.2, nlevels=8, edgeThreshold=31, firstLevel=0,
                         WTA_K=2, scoreType=cv2.ORB_HARRIS_SCORE, patchSize=31, fastThreshold=20)
    kps = orb.detect(img, None)
    keypoints = np.array([[k.pt[0], k.pt[1], k.size, k.angle] for k in kps], dtype=np.float32).reshape(-1, 4)
    scores = np.array([k.response for k in kps], dtype=np.float32)
    with open(args.out, "wb") as f:  # a file object: np.savez would append ".npz" to a name without it
        np.savez(f, keypoints=keypoints, scores=scores)


if __name__ == "__main__":
    main()
