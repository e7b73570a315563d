"""The packed-array layouts (``kernel.layout``), generated from one specification per array:
offsets contiguous and non-overlapping, each count the sum of its widths, names unique, the
offsets the hand-numbered layout had (so the generated one is the same layout), and a module
that stays free of NumPy and Numba."""

import subprocess
import sys

import pytest

from auxbear.kernel import layout as L

# Offsets as the hand-numbered layout had them before it was generated (commit 19686e6):
# the kernels, the stored files and the tests all index with these. New slots are appended:
# N_PARAMS grew from 22 by the base shock's four (P_SHOCK_*), the drop issue's twelve
# (gravity, spin, friction law, race) and the coast-down's P_UNTIL; N_STATE from 12 by five (TH, SPIN, RACE, W_FRIC,
# W_DAMP), which widens A_FINAL_STATE; N_ACCUM by that, eight whirl and spin slots and the
# ball bearing's three, a thermal network's twelve, the supervisor's state at the end and
# the backward whirl episodes' fifteen;
# N_DIAG by the ball bearing's largest
# ball load and a network's temperatures and clearance; N_PARAMS by its temperature limit.
HAND_NUMBERED = {
    "XR": 0, "VXR": 2, "XB": 4, "IX": 8, "XP": 10, "YP": 11, "TH": 12, "N_STATE": 17,
    "P_M_R": 0, "P_OMEGA": 3, "P_C_R": 5, "P_DELTA_STAR": 9, "P_KI": 16, "P_R_R": 17,
    "P_XSS_RE": 18, "P_EARLY_RUB": 21, "P_SHOCK_AX": 22, "P_GX": 26, "N_PARAMS": 40,
    "C_LAW": 0, "C_G3": 3, "C_SUP": 7, "C_SUP_ON": 13, "C_LAW_START": 14, "N_CTRL": 15,
    "D_STROKE": 0, "D_SATURATED": 3, "N_DIAG": 11,
    "A_PEAK_FORCE": 0, "A_STEPS": 7, "A_WIN_REL_ANGMOM": 15, "A_WIN_SYNC": 16,
    "A_WIN_ANTI": 18, "A_WIN_P5": 20, "A_WIN_M3": 22, "A_WIN_REL_FWD": 24,
    "A_WIN_REL_BWD": 26, "A_WIN_FORCE_4X": 28, "A_ACT_ENERGY": 30, "A_SUP_DETECT": 35,
    "A_EARLY_REASON": 41, "A_FINAL_T": 42, "A_FINAL_STATE": 43, "A_MAX_ORBIT": 60,
    "N_ACCUM": 99, "M_K_B": 2, "N_MOUNT": 6,
}  # fmt: skip


@pytest.mark.parametrize("count", list(L.LAYOUTS))
def test_slots_are_contiguous_and_the_count_is_their_total_width(count):
    spec = L.LAYOUTS[count]
    end = 0
    for name, width, doc in spec:
        offset = getattr(L, name)
        assert type(offset) is int and offset == end, name  # starts where the last ended
        assert width >= 1 and doc.strip(), name
        end = offset + width
    assert getattr(L, count) == end == sum(width for _, width, _ in spec)


def test_slot_names_are_unique_across_arrays():
    names = [name for spec in L.LAYOUTS.values() for name, _, _ in spec]
    assert len(names) == len(set(names))


@pytest.mark.parametrize("name, offset", sorted(HAND_NUMBERED.items()))
def test_generated_offsets_are_the_hand_numbered_ones(name, offset):
    assert getattr(L, name) == offset


COMPLEX = ("A_WIN_SYNC", "A_WIN_ANTI", "A_WIN_P5", "A_WIN_M3", "A_WIN_REL_FWD", "A_WIN_REL_BWD",
           "A_WIN_FORCE_4X")  # fmt: skip


def test_complex_sums_take_two_slots_and_the_final_state_a_whole_state():
    widths = {name: width for spec in L.LAYOUTS.values() for name, width, _ in spec}
    assert [widths[name] for name in COMPLEX] == [2] * len(COMPLEX)
    assert widths["A_FINAL_STATE"] == L.N_STATE


def test_define_slots_refuses_a_name_twice():
    namespace = {}
    assert L.define_slots((("X", 1, "x"), ("V", 2, "v")), namespace, "N") == 3
    assert namespace == {"X": 0, "V": 1, "N": 3}
    with pytest.raises(AssertionError, match="X"):
        L.define_slots((("X", 1, "again"),), namespace, "M")


def test_layout_imports_nothing_heavy():
    code = (
        "import sys, auxbear.kernel.layout\n"
        "print(sorted(m for m in ('numpy', 'numba') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
