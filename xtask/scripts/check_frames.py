"""Reads Ricochet's VTU frames with VTK's own XML reader (the one ParaView uses) and checks them.

Usage: python3 check_frames.py BINARY_DIR ASCII_DIR
Both folders hold the same run written with binary (appended raw) and ASCII frames: every
frame must load, have one vertex per particle, carry the solver's and the observer's arrays,
and hold the same values in both encodings. Exits 1 with a message on the first problem.
"""
import glob
import os
import sys

import vtk

ARRAYS = ["velocity_m_s", "pressure_pa", "density_kg_m3", "damage", "plastic_strain", "body", "id", "cloud"]


def load(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK reader error {r.GetErrorCode()}")
    g = r.GetOutput()
    n = g.GetNumberOfPoints()
    if n == 0 or g.GetNumberOfCells() != n:
        raise SystemExit(f"{path}: {n} points, {g.GetNumberOfCells()} cells")
    pd = g.GetPointData()
    out = {"points": values(g.GetPoints().GetData())}
    for a in ARRAYS:
        arr = pd.GetArray(a)
        if arr is None:
            raise SystemExit(f"{path}: no array {a}")
        if arr.GetNumberOfTuples() != n:
            raise SystemExit(f"{path}: array {a} has {arr.GetNumberOfTuples()} tuples for {n} points")
        out[a] = values(arr)
    return out


def values(arr):
    """Every component of every tuple, as Python floats (no numpy needed)."""
    c = arr.GetNumberOfComponents()
    return [arr.GetComponent(i, k) for i in range(arr.GetNumberOfTuples()) for k in range(c)]


def main():
    binary, ascii_ = sys.argv[1], sys.argv[2]
    frames = sorted(glob.glob(os.path.join(binary, "frames", "*.vtu")))
    if not frames:
        raise SystemExit(f"{binary}: no frames")
    for f in frames:
        b = load(f)
        a = load(os.path.join(ascii_, "frames", os.path.basename(f)))
        for k in b:
            scale = 1 + max(abs(x) for x in b[k])
            if len(b[k]) != len(a[k]) or any(abs(x - y) > 1e-12 * scale for x, y in zip(b[k], a[k])):
                raise SystemExit(f"{f}: {k} differs between binary and ASCII frames")
    print(f"{len(frames)} frames read by VTK {vtk.vtkVersion.GetVTKVersion()}: binary and ASCII agree")


main()
