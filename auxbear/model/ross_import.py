"""Rotors built in ROSS (``ross-rotordynamics``, the optional ``auxbear[ross]`` extra) as
auxbear ``ShaftModel`` matrices.

ROSS 2.x has six degrees of freedom per node, ``(x, y, z, alpha, beta, theta)``: the two
lateral shifts, the axial one, the rotation about x (``alpha``), about y (``beta``) and the
torsion about z. Its global index is ``6 * node + k``. Its rotations are right-handed about
the axes, as auxbear's: ``alpha = -dy/dz`` is auxbear's ``theta_x`` and ``beta = dx/dz``
its ``theta_y``, so the conversion keeps ``(0, 1, 3, 4)`` of each node with no sign change;
the gyroscopic matrix has the same sign for a spin turning from +x towards +y (ROSS's
``M q'' + (C + Omega G) q' + K q = F``). The axial and torsional DOFs (``z``, ``theta``) are
dropped: ROSS's shaft and disk matrices do not couple them to the lateral ones (an axial
force or torque in a shaft element changes lateral terms only), and ``from_ross`` refuses a
rotor where they would be coupled.

ROSS is imported on first use, so this module imports without it.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from auxbear.model.shaft import DOF, ShaftModel, X, Y

ROSS_DOF = 6  # per node in ROSS 2.x: x, y, z, alpha, beta, theta
LATERAL = (0, 1, 3, 4)  # ROSS's x, y, alpha, beta: auxbear's x, y, theta_x, theta_y
_COEFFICIENTS = ("kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx", "mxx", "myy", "mxy", "myx")


@contextlib.contextmanager
def _quiet():
    """Silence ROSS's import: its ``ccp`` dependency prints a REFPROP notice from C to file
    descriptor 1 and warns that REFPROP is missing (it falls back to CoolProp)."""
    sys.stdout.flush()
    try:
        saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    except OSError:  # no file descriptor 1: nothing to silence there
        saved = devnull = None
    try:
        if saved is not None:
            os.dup2(devnull, 1)
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)


def import_ross():
    """The ``ross`` module, imported quietly on first use.

    ROSS 2.3 registers a plotly theme with a ``scattermapbox`` entry, which plotly 7
    removed: there its import fails. The theme's invalid entries are skipped for the import
    (ROSS's plots keep the rest of its theme). ROSS also makes its theme and the ``browser``
    renderer plotly's defaults; auxbear's plotly defaults are put back afterwards."""
    if sys.modules.get("ross") is not None:
        return sys.modules["ross"]
    try:
        import plotly.graph_objects as go
        import plotly.io as pio
    except ImportError:
        go = pio = None
    if go is not None:
        template, defaults = go.layout.Template, (pio.templates.default, pio.renderers.default)

        class _Lenient(template):
            def __init__(self, *args, **kwargs):
                kwargs.setdefault("skip_invalid", True)
                super().__init__(*args, **kwargs)

        go.layout.Template = _Lenient
    try:
        with _quiet():
            import ross
    except ImportError as e:
        raise ImportError(
            f"this needs ROSS: pip install 'auxbear[ross]' ({str(e).splitlines()[0]})"
        ) from None
    finally:
        if go is not None:
            go.layout.Template = template
            pio.templates.default, pio.renderers.default = defaults
    return ross


def _speed_dependent(bearing) -> bool:
    for name in _COEFFICIENTS:
        values = np.atleast_1d(np.asarray(getattr(bearing, name, 0.0), dtype=float))
        if values.size > 1 and np.ptp(values) != 0:
            return True
    return False


def from_ross(rotor, *, include_bearings: bool = False, bearing_speed: float | None = None):
    """The lateral ``ShaftModel`` of a ``ross.Rotor``: node positions [m] and ``M``, ``K``,
    ``G`` and ``C`` at zero speed, in auxbear's DOF order ``(x, y, theta_x, theta_y)`` per
    node (ROSS's ``(x, y, alpha, beta)``; its axial ``z`` and torsional ``theta`` DOFs are
    dropped, see the module docstring).

    By default the rotor is bare: shaft elements and disks (ROSS's ``M0``, ``K0``, ``C0``,
    ``G0``), with ROSS's bearing and seal elements ignored, since auxbear applies its own
    magnetic and auxiliary bearings. ``C`` is the shaft elements' proportional damping
    (``alpha M + beta K`` of each ``ShaftElement``), ``None`` where that is zero. Point
    masses (support masses beyond the shaft's nodes) are left out with the bearings.
    ROSS's angular-acceleration stiffness ``Ksdt`` is not carried (auxbear spins at a
    constant speed).

    ``include_bearings=True`` adds each bearing's lateral 2 x 2 stiffness, damping and mass
    coefficients (``kxx, kxy, kyx, kyy`` and the ``c`` and ``m`` ones; ``kzz`` is dropped
    with ``z``) to ``K``, ``C`` and ``M`` at its node. A ``ShaftModel`` has constant
    matrices, so a bearing whose coefficients vary with speed needs ``bearing_speed``
    [rad/s], the speed at which ROSS interpolates them; without it ``ValueError``. A
    bearing linked to a point mass (``n_link``) adds DOFs that auxbear has no place for:
    ``ValueError``.
    """
    ross = import_ross()
    if not isinstance(rotor, ross.Rotor):
        raise TypeError(f"from_ross takes a ross.Rotor, not {type(rotor).__name__}")
    multi = tuple(getattr(ross, n) for n in ("CoAxialRotor", "MultiRotor") if hasattr(ross, n))
    if isinstance(rotor, multi) or rotor.number_dof != ROSS_DOF:
        raise ValueError(
            f"from_ross converts a single shaft with {ROSS_DOF} DOF per node (ROSS 2.x), "
            f"not a {type(rotor).__name__} with {rotor.number_dof}"
        )
    nodes = np.asarray(rotor.nodes, dtype=int)
    positions = np.asarray(rotor.nodes_pos, dtype=float)
    if np.any(np.diff(positions) <= 0):
        raise ValueError("from_ross needs the rotor's nodes at increasing axial positions")
    keep = (ROSS_DOF * nodes[:, None] + np.array(LATERAL)).ravel()
    dropped = np.setdiff1d(np.arange(rotor.ndof), keep)
    for name in ("M0", "K0", "C0", "G0"):
        coupling = getattr(rotor, name)[np.ix_(keep, dropped)]
        if np.any(coupling != 0):
            raise ValueError(
                f"ROSS's {name} couples the lateral DOFs to axial, torsional or point-mass "
                f"ones (max {np.abs(coupling).max():.3g}): they cannot be dropped"
            )
    sel = np.ix_(keep, keep)
    M, K, C, G = (np.array(getattr(rotor, n)[sel]) for n in ("M0", "K0", "C0", "G0"))
    if include_bearings:
        where = {int(n): i for i, n in enumerate(nodes)}
        for brg in rotor.bearing_elements:
            tag = brg.tag or type(brg).__name__
            if brg.n_link is not None:
                raise ValueError(
                    f"bearing {tag!r} links node {brg.n} to {brg.n_link} (a support mass):"
                    " ShaftModel has no DOFs for it"
                )
            if _speed_dependent(brg) and bearing_speed is None:
                raise ValueError(
                    f"bearing {tag!r} has speed-dependent coefficients: pass "
                    "bearing_speed [rad/s] to take them at one speed"
                )
            speed = 0.0 if bearing_speed is None else float(bearing_speed)
            b = DOF * where[int(brg.n)]
            xy = np.ix_([b + X, b + Y], [b + X, b + Y])
            K[xy] += np.asarray(brg.K(speed), dtype=float)[:2, :2]
            C[xy] += np.asarray(brg.C(speed), dtype=float)[:2, :2]
            M[xy] += np.asarray(brg.M(speed), dtype=float)[:2, :2]
    return ShaftModel(positions, M, K, G, C if np.any(C) else None)


ROSS_MAX_BYTES = 64 * 2**20  # a saved ROSS rotor of thousands of elements is a few MiB
ROSS_MAX_DEPTH = 32  # a saved rotor nests tables about four deep


def check_ross_file(data: bytes, path: Path) -> None:
    """Refuse, in one ``StudyError`` line, a ROSS file that is not TOML or JSON, does not
    parse, or nests deeper than a saved rotor does, before ROSS reads it (TOML and JSON have
    no aliases, so the byte limit bounds the document)."""
    import json
    import tomllib

    from auxbear.errors import StudyError

    what = f"system: rotor.file {path}"
    kind = path.suffix.lower()
    if kind not in (".toml", ".json"):
        raise StudyError(f"{what}: ROSS saves rotors as .toml or .json; name such a file")
    try:
        text = data.decode("utf-8")
        doc = tomllib.loads(text) if kind == ".toml" else json.loads(text)
    except (UnicodeDecodeError, ValueError) as e:  # TOMLDecodeError, JSONDecodeError
        why = " ".join(str(e).split())[:200]
        raise StudyError(f"{what}: not a readable {kind[1:].upper()} file ({why})") from None
    except RecursionError:
        raise StudyError(f"{what}: nested too deeply to be a saved ROSS rotor") from None
    stack = [(doc, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > ROSS_MAX_DEPTH:
            raise StudyError(
                f"{what}: nested more than {ROSS_MAX_DEPTH} levels, not a saved ROSS rotor"
            )
        children = node.values() if isinstance(node, dict) else node
        if isinstance(node, (dict, list)):
            stack.extend((c, depth + 1) for c in children if isinstance(c, (dict, list)))


def load_ross(path, **options) -> ShaftModel:
    """``from_ross`` of a rotor saved by ROSS's ``Rotor.save`` (a ``.toml`` or ``.json``
    file; ROSS warns when it was saved by another ROSS version). ``options`` go to
    ``from_ross``."""
    path = Path(path)
    if path.suffix.lower() not in (".toml", ".json"):
        raise ValueError(f"{path}: ROSS saves rotors as .toml or .json")
    if not path.is_file():
        raise FileNotFoundError(path)
    ross = import_ross()
    return from_ross(ross.Rotor.load(path), **options)
