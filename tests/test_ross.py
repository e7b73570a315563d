"""auxbear's Timoshenko shaft matrices against ROSS's (the optional ``auxbear[ross]`` extra),
and the import of ROSS rotors (``from_ross``, ``load_ross``).

The same rotor is built on both sides: a solid, a hollow and a solid section (9 + 4 + 3
elements) of steel, with two disks. ROSS's element is Genta's conical one, which for a
cylinder reduces to the Friswell / Nelson element auxbear uses: given the same shear
parameter ``phi`` the matrices agree to rounding (measured max |difference| / max |entry|
at most 1.6e-16 for M, K and G; entrywise at most 1.4e-14, where node sums cancel), so the
tolerance is 1e-12 of the largest entry. ROSS's shear coefficients differ from auxbear's Hutchinson one: its
``"hutchinson"`` option has ``(1 + nu)`` where Hutchinson (2001) has ``(1 + nu)^2`` (for
nu = 0.3 a kappa 1.3 times too small: K differs by 22 % of its largest entry), and its
default ``"cowper"`` is Cowper's (K off by 4 %). So the full case sets ROSS's ``phi`` to
auxbear's (ROSS's matrices read the element's ``phi``), and a second case compares with
shear off on both sides.

Without ROSS these tests skip, unless AUXBEAR_REQUIRE_ROSS is set: then they fail.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys

import numpy as np
import pytest

import auxbear.model.shaft as shaft
from auxbear.model.ross_import import from_ross, import_ross, load_ross
from auxbear.model.shaft import DOF, Disk, Section, X, Y, assemble, hutchinson_shear_coefficient

E, NU, RHO = 2.1e11, 0.3, 7850.0
SECTIONS = [
    Section(0.18, 0.06, 0.0, 9),
    Section(0.24, 0.09, 0.05, 4),
    Section(0.12, 0.05, 0.0, 3),
]
DISKS = [Disk(4, 6.5, 0.040, 0.022), Disk(11, 11.0, 0.085, 0.046)]
RTOL = 1e-12  # of the largest entry: the measured agreement is at rounding (<= 1.6e-16)


@pytest.fixture(scope="module")
def rs():
    # not pytest.importorskip("ross"): a plain `import ross` of ROSS 2.3 fails on plotly 7,
    # which import_ross works around
    if not os.environ.get("AUXBEAR_REQUIRE_ROSS") and importlib.util.find_spec("ross") is None:
        pytest.skip("ROSS is not installed (pip install 'auxbear[ross]')")
    return import_ross()


def ross_rotor(rs, shear="hutchinson", phi_from_auxbear=False, bearings=(), point_masses=()):
    steel = rs.Material(name="auxbear_steel", rho=RHO, E=E, Poisson=NU)
    elements = []
    for s in SECTIONS:
        for _ in range(s.elements):
            el = rs.ShaftElement(
                L=s.length / s.elements,
                idl=s.inner_diameter,
                odl=s.outer_diameter,
                material=steel,
                shear_effects=shear is not None,
                shear_method_calc=shear or "cowper",
            )
            if phi_from_auxbear:
                el.kappa = hutchinson_shear_coefficient(NU, s.inner_diameter, s.outer_diameter)
                el.phi = 12 * E * el.Ie / (steel.G_s * el.kappa * el.A * el.L**2)
            elements.append(el)
    disks = [rs.DiskElement(n=d.node, m=d.mass, Id=d.diametral_inertia, Ip=d.polar_inertia)
             for d in DISKS]  # fmt: skip
    return rs.Rotor(elements, disks, list(bearings), list(point_masses))


def assert_same(a, b, names="MKG"):
    np.testing.assert_array_equal(a.nodes, b.nodes)
    for n in names:
        A, B = getattr(a, n), getattr(b, n)
        np.testing.assert_allclose(B, A, rtol=RTOL, atol=RTOL * np.abs(A).max(), err_msg=n)


def test_the_matrices_agree_with_ross_given_the_same_shear(rs, validation):
    """Shear, rotary inertia and gyroscopics on: ROSS's ``phi`` set to auxbear's."""
    ours = assemble(SECTIONS, E, NU, RHO, DISKS)
    theirs = from_ross(ross_rotor(rs, phi_from_auxbear=True))
    for n in "MKG":
        A, B = getattr(ours, n), getattr(theirs, n)
        validation(
            f"Shaft matrices against ROSS 2.3: {n}",
            np.abs(B - A).max() / np.abs(A).max(),
            RTOL,
            "ROSS's elements, same stepped hollow shaft, disks, shear coefficient",
            unit="of the largest entry",
        )
    assert_same(ours, theirs)


def test_the_matrices_agree_with_ross_without_shear(rs, monkeypatch):
    """An infinite shear coefficient is auxbear's ``phi = 0``, ROSS's ``shear_effects=False``."""
    monkeypatch.setattr(shaft, "hutchinson_shear_coefficient", lambda *_: math.inf)
    ours = assemble(SECTIONS, E, NU, RHO, DISKS)
    assert_same(ours, from_ross(ross_rotor(rs, shear=None)))


def test_ross_hutchinson_coefficient_lacks_a_factor_of_one_plus_nu(rs):
    """ROSS 2.3's ``"hutchinson"`` kappa is auxbear's (Hutchinson 2001, the accepted
    6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2) of a solid circle) over (1 + nu); a ROSS that fixes
    this passes too, and then ``phi_from_auxbear`` is no longer needed."""
    rotor = ross_rotor(rs)
    for el in rotor.shaft_elements:
        ours = hutchinson_shear_coefficient(NU, el.idl, el.odl)
        assert el.kappa in (pytest.approx(ours, rel=1e-12), pytest.approx(ours / (1 + NU)))
    # what the difference does: measured 0.22 of K's largest entry (0.04 with Cowper's)
    ours = assemble(SECTIONS, E, NU, RHO, DISKS)
    theirs = from_ross(rotor)
    diff = np.abs(theirs.K - ours.K).max() / np.abs(ours.K).max()
    assert diff < 0.3


def test_dof_order_and_signs(rs):
    """One element and a disk: ROSS's (x, y, alpha, beta) land on auxbear's (x, y, theta_x,
    theta_y) with theta_y = dx/dz (K[x0, ty0] > 0, as in the x plane's (w, w') element) and
    theta_x = -dy/dz (K[y0, tx0] < 0), and the disk's G has +I_p at (theta_x, theta_y)."""
    steel = rs.Material(name="auxbear_steel", rho=RHO, E=E, Poisson=NU)
    el = rs.ShaftElement(L=0.1, idl=0.0, odl=0.05, material=steel, shear_effects=False)
    m = from_ross(rs.Rotor([el], [rs.DiskElement(n=0, m=1.0, Id=0.1, Ip=0.3)]))
    TX, TY = 2, 3
    assert m.K[X, TY] > 0 and m.K[Y, TX] < 0
    assert m.K[DOF + X, TY] < 0 and m.K[DOF + Y, TX] > 0
    assert m.G[TX, TY] > 0 and m.G[TY, TX] == -m.G[TX, TY]
    assert m.M.shape == (2 * DOF, 2 * DOF)


def test_from_ross_ignores_bearings_unless_asked(rs):
    k, c = 3e7, 2e3
    bearings = [rs.BearingElement(n=0, kxx=k, kyy=2 * k, kxy=0.1 * k, cxx=c),
                rs.BearingElement(n=16, kxx=k, cxx=c)]  # fmt: skip
    rotor = ross_rotor(rs, phi_from_auxbear=True, bearings=bearings)
    ours = assemble(SECTIONS, E, NU, RHO, DISKS, supports=[(16, k)])
    bare = from_ross(rotor)
    assert bare.C is None
    assert_same(assemble(SECTIONS, E, NU, RHO, DISKS), bare)
    full = from_ross(rotor, include_bearings=True)
    ours.K[X, X] += k
    ours.K[Y, Y] += 2 * k
    ours.K[X, Y] += 0.1 * k
    assert_same(ours, full)
    expected_c = np.zeros_like(ours.K)
    for node in (0, 16):
        expected_c[DOF * node + X, DOF * node + X] = expected_c[DOF * node + Y, DOF * node + Y] = c
    np.testing.assert_allclose(full.C, expected_c, rtol=0, atol=1e-9)


def test_speed_dependent_bearings_need_a_speed(rs):
    speeds = [0.0, 500.0, 1000.0]
    brg = rs.BearingElement(n=0, kxx=[1e7, 2e7, 3e7], cxx=[1e3, 1e3, 1e3], frequency=speeds)
    rotor = ross_rotor(rs, phi_from_auxbear=True, bearings=[brg])
    assert from_ross(rotor).K[X, X] == from_ross(ross_rotor(rs, phi_from_auxbear=True)).K[X, X]
    with pytest.raises(ValueError, match="bearing_speed"):
        from_ross(rotor, include_bearings=True)
    bare = from_ross(rotor)
    at = from_ross(rotor, include_bearings=True, bearing_speed=500.0)
    assert at.K[X, X] - bare.K[X, X] == pytest.approx(2e7, rel=1e-9)


def test_bearings_linked_to_a_support_mass_are_refused(rs):
    bearings = [rs.BearingElement(n=0, kxx=1e7, cxx=0, n_link=17),
                rs.BearingElement(n=17, kxx=1e8, cxx=0)]  # fmt: skip
    masses = [rs.PointMass(n=17, m=2.0)]
    rotor = ross_rotor(rs, phi_from_auxbear=True, bearings=bearings, point_masses=masses)
    assert rotor.ndof > 6 * 17  # the point mass's DOFs come after the nodes'
    assert_same(assemble(SECTIONS, E, NU, RHO, DISKS), from_ross(rotor))
    with pytest.raises(ValueError, match="support mass"):
        from_ross(rotor, include_bearings=True)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_load_ross_reads_a_saved_rotor(rs, tmp_path, suffix):
    """Saved and loaded, the rotor gives the same matrices (ROSS recomputes its elements
    from the saved parameters; with shear off, they are auxbear's)."""
    rotor = ross_rotor(rs, shear=None)
    path = tmp_path / f"rotor{suffix}"
    rotor.save(path)
    assert_same(from_ross(rotor), load_ross(path))
    with pytest.raises(ValueError, match="toml or .json"):
        load_ross(tmp_path / "rotor.yaml")
    with pytest.raises(FileNotFoundError):
        load_ross(tmp_path / "missing.toml")


def test_from_ross_takes_only_a_rotor(rs):
    with pytest.raises(TypeError, match="ross.Rotor"):
        from_ross(assemble(SECTIONS, E, NU, RHO))


def test_a_missing_ross_is_a_one_line_error_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ross", None)  # `import ross` now fails
    with pytest.raises(ImportError, match=r"auxbear\[ross\]") as err:
        from_ross(object())
    assert "\n" not in str(err.value)


def test_a_saved_ross_rotor_runs_as_a_rotor_description(rs, tmp_path):
    """``rotor: {kind: ross, file}``: the imported matrices are ``load_ross``'s, the study
    runs and ``auxbear modes`` reads it; a station off the rotor's nodes is a one-line error."""
    import yaml

    from auxbear.errors import StudyError
    from auxbear.execution.simulate import simulate
    from auxbear.rotors.linearised import modes
    from auxbear.study import load_study

    rotor = ross_rotor(rs, shear=None)
    rotor.save(tmp_path / "rotor.toml")
    doc = {
        "name": "ross",
        "system": {
            "rotor": {"kind": "ross", "file": "rotor.toml", "reduction": {"modes": 3}},
            "unbalances": [{"position": 0.30, "magnitude": 1e-3}],
            "magnetic_bearings": [{"name": "A", "position": 0.04}, {"name": "B", "position": 0.46}],
            "auxiliary_bearings": [
                {"name": "A", "position": 0.02},
                {"name": "B", "position": 0.50},
            ],
        },
        "integration": {"method": "rk4", "dt": 2e-6, "t_end": 0.02},
        "metrics": {"final_window": 0.01},
        "cases": [{"name": "c", "initial": {"V": 0.3, "beta_deg": 135, "shape": "conical"}}],
    }
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(doc))
    (case,) = load_study(path).cases()
    model = case.stations.model
    assert_same(load_ross(tmp_path / "rotor.toml"), model.physical, names="MKG")
    assert model.size == 4 + 2 * 3 + model.basis.static_shapes
    result = simulate(case)
    assert result.metrics["status"] == "ok" and result.metrics["A.peak_contact_force"] > 0
    assert modes(model, 1000.0)[0].frequency_hz > 0
    doc["system"]["auxiliary_bearings"][1]["position"] = 0.51
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(StudyError, match="not at a node"):
        load_study(path).cases()
