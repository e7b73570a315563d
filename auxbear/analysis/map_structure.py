"""A map file's basin structure in one summary (``auxbear structure``): basin entropy and
the ln 2 test, the uncertainty exponent, and the finite-time recovery fraction."""

from __future__ import annotations

import math

import numpy as np

from auxbear.analysis.basin_structure import (
    basin_entropy,
    recovered_within,
    recovery_times,
    uncertainty_exponent,
)
from auxbear.analysis.classify import CLASS_CODES
from auxbear.errors import StudyError

DEFAULT_TIMES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0)


def structure_summary(h5, box: int = 5, times=DEFAULT_TIMES, layer: str = "class") -> dict:
    """Basin structure of the map file ``h5``'s ``layer`` (``class``, the class at the
    map's horizon, or ``destination`` where the map has one)."""
    if h5.attrs.get("file_kind") != "map":
        raise StudyError(f"{h5.filename}: not a map file (auxbear map writes them)")
    g = h5["map"]
    if layer not in ("class", "destination") or layer not in g:
        raise StudyError(f"--layer {layer}: give class or destination (where the map has one)")
    classes = np.asarray(g[layer][()], dtype=np.int64)
    if box < 2 or min((s for s in classes.shape if s > 1), default=1) < box:
        raise StudyError(
            f"--box {box}: give a box of 2 cells or more, within the grid {classes.shape}"
        )
    entropy = basin_entropy(classes, box)
    unc = uncertainty_exponent(classes)
    cls = np.asarray(g["class"][()], dtype=np.int64)
    t = recovery_times(cls, g["last_contact_time"][()], g["rub_end_time"][()], CLASS_CODES)
    # Refinement simulates boundary cells preferentially, so the simulated cells are not a
    # fair sample of the map; its coarse lattice (every 2**levels points, all simulated) is.
    from auxbear.execution.maps import level_points
    from auxbear.store.mapfile import class_layers

    stride = 2 ** int(h5.attrs["refine_levels"])
    lattice = np.ix_(*(level_points(n, stride) for n in cls.shape))
    frac, err, n = recovered_within(t[lattice], times)
    return {
        "layer": layer,
        "layer_label": class_layers(h5)[layer]["label"],  # what the grid is, in words
        "grid": list(classes.shape),
        "basin_entropy": {
            "box": box,
            "S_b": entropy.S_b,
            "S_bb": entropy.S_bb,
            "boxes": entropy.boxes,
            "boundary_boxes": entropy.boundary_boxes,
            "ln2": math.log(2),
            "fractal_by_ln2_test": entropy.fractal,
        },  # fmt: skip
        "uncertainty_exponent": {
            "alpha": unc.alpha,
            "eps_cells": list(unc.eps),
            "resolved": resolved(unc),
            "uncertain_fraction": list(unc.fraction),
            "boundary_dimension": unc.boundary_dimension,
        },  # fmt: skip
        "recovered_within": {
            "cells": n,
            "lattice_stride": stride,
            "T": list(times),
            "fraction": frac.tolist(),
            "stderr": err.tolist(),
        },  # fmt: skip
    }


MAX_UNCERTAIN_AT_ONE = 0.1  # above this, the boundary fills the grid: f(eps) saturates
MIN_EPS_POINTS = 3


def resolved(unc) -> bool:
    """Whether the grid resolves the boundary well enough for a scaling fit: few cells
    uncertain at one step, and at least three eps values."""
    return len(unc.eps) >= MIN_EPS_POINTS and unc.fraction[0] < MAX_UNCERTAIN_AT_ONE


def print_structure(path, s: dict) -> None:
    e, u, r = s["basin_entropy"], s["uncertainty_exponent"], s["recovered_within"]
    what = s.get("layer_label", s["layer"])
    print(f"{path}: basin structure of the {what} (grid /map/{s['layer']}, "
          f"{' x '.join(map(str, s['grid']))} cells)")  # fmt: skip
    verdict = (
        "fractal (S_bb > ln 2)" if e["fractal_by_ln2_test"] else "not shown fractal (S_bb <= ln 2)"
    )
    print(f"  basin entropy S_b = {e['S_b']:.4f}, boundary S_bb = {e['S_bb']:.4f} "
          f"({e['boundary_boxes']} of {e['boxes']} boxes of {e['box']} x {e['box']} cells): {verdict}")  # fmt: skip
    fr = ", ".join(f"{f:.4f}" for f in u["uncertain_fraction"])
    print(f"  uncertainty exponent alpha = {u['alpha']:.3f} (1: smooth boundary), boundary "
          f"dimension {u['boundary_dimension']:.3f}; f(eps) at eps = {u['eps_cells']} cells: {fr}")  # fmt: skip
    if not u["resolved"]:
        print(f"    (not resolved: {100 * u['uncertain_fraction'][0]:.0f} % of cells are uncertain at "
              "one step, or too few eps; the exponent needs a finer grid, e.g. 200 x 200)")  # fmt: skip
    print(f"  recovered within T, over the {r['cells']} cells of the coarse lattice "
          f"(every {r['lattice_stride']} points: a fair sample; refinement's extra cells are not):")  # fmt: skip
    for T, f, se in zip(r["T"], r["fraction"], r["stderr"], strict=True):
        print(f"    T = {T:g} s: {100 * f:.1f} +- {100 * se:.1f} %")
