#!/usr/bin/python3
"""Reads a run's ParaView frames with VTK's own XML readers (an independent reader) and checks
them against the run's NumPy dumps: velocity.npy (the last step), planes_STEP.npy (pressure),
fibers_STEP.npy (points), and the step-0 tension against the law at the rest stretch.

usage: read_vtk.py RUN_DIR STEP K T0 (the torus law's stiffness and rest stretch)
"""
import json
import os
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read(reader, path):
    r = reader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def frame(fr, stem, step, ext):
    """DIR/STEM_STEP.EXT, or its parallel form .pEXT (pieces of MPI ranks): VTK's readers."""
    path = os.path.join(fr, "%s_%06d.%s" % (stem, step, ext))
    if os.path.exists(path):
        return read(vtk.vtkXMLImageDataReader if ext == "vti" else vtk.vtkXMLPolyDataReader, path)
    path = os.path.join(fr, "%s_%06d.p%s" % (stem, step, ext))
    return read(vtk.vtkXMLPImageDataReader if ext == "vti" else vtk.vtkXMLPPolyDataReader, path)


def main():
    run, step, k, t0 = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    fr = os.path.join(run, "frames")
    im = frame(fr, "frame", step, "vti")
    u = np.load(os.path.join(run, "velocity.npy"))  # (3, n, n, n) [c][z][y][x]
    n = u.shape[1]
    assert im.GetDimensions() == (n, n, n), im.GetDimensions()
    assert np.allclose(im.GetSpacing(), 1.0 / n) and im.GetOrigin() == (0, 0, 0)
    vel = vtk_to_numpy(im.GetPointData().GetArray("velocity"))  # x fastest
    assert vel.shape == (n ** 3, 3)
    for c in range(3):
        assert np.array_equal(vel[:, c], u[c].reshape(-1)), "velocity %d" % c
    p = vtk_to_numpy(im.GetPointData().GetArray("pressure")).reshape(n, n, n)
    planes = np.load(os.path.join(fr, "planes_%06d.npy" % step))
    assert np.array_equal(p[n // 2], planes[0, 3]), "pressure on z = 1/2"

    with open(os.path.join(fr, "index.json")) as f:
        groups = json.load(f)["groups"]
    for s in (0, step):
        poly = frame(fr, "fibers", s, "vtp")
        pts = vtk_to_numpy(poly.GetPoints().GetData())
        ref = np.load(os.path.join(fr, "fibers_%06d.npy" % s))  # group by group, k nf + l
        mine, start = [], 0
        for g in groups:
            nf, np_ = g["fibers"], g["points_per_fiber"]
            block = ref[:, start:start + nf * np_].reshape(3, np_, nf)
            mine.append(block.transpose(2, 1, 0).reshape(-1, 3))  # fiber l, then point k
            start += nf * np_
        assert np.array_equal(pts, np.concatenate(mine)), "fiber points at step %d" % s
        assert poly.GetNumberOfLines() == sum(g["fibers"] for g in groups)
        cells = poly.GetLines()
        assert cells.GetNumberOfConnectivityIds() == len(pts) + poly.GetNumberOfLines()  # closed
        if s == 0:  # the outer layer's tension from its points, ds = helix length / points
            ten = vtk_to_numpy(poly.GetPointData().GetArray("tension"))
            nf, np_ = groups[0]["fibers"], groups[0]["points_per_fiber"]
            R = 0.25
            r = np.sqrt(2) * R / 3
            phi = np.linspace(0, 2 * np.pi, 400001)
            speed = np.sqrt((R + r * np.cos(3 * phi)) ** 2 + 9 * r * r)
            ds = np.trapz(speed, phi) / np_
            x = pts[:nf * np_].reshape(nf, np_, 3)
            link = np.linalg.norm(np.roll(x, -1, axis=1) - x, axis=2) / ds
            sig = np.where(link > t0, k * (link - t0) ** 2, 0.0)
            want = 0.5 * (sig + np.roll(sig, 1, axis=1))
            got = ten[:nf * np_].reshape(nf, np_)
            assert np.allclose(got, want, rtol=1e-6), np.abs(got / want - 1).max()
        force = vtk_to_numpy(poly.GetPointData().GetArray("force"))
        assert force.shape == pts.shape
        act = vtk_to_numpy(poly.GetPointData().GetArray("activation"))  # a passive torus: 0
        assert act.shape == (len(pts),) and not act.any(), "activation"
    print("ok")


if __name__ == "__main__":
    main()
