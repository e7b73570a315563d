"""What ``auxbear sensitivity`` and ``auxbear modes`` say beside their tables about a loop
that is unstable or sampled (docs/guide/digital.md)."""

from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from auxbear.cli import app
from tests.test_rotors import POINT


def _system(tmp_path, **bearing):
    path = tmp_path / "system.yaml"
    path.write_text(yaml.safe_dump({**POINT, "magnetic_bearings": [{"name": "MB", **bearing}]}))
    return str(path)


ZONE_A = {"w_n": 880.0, "zeta": 0.5}


@pytest.mark.parametrize(
    "bearing, unstable",
    [
        # the zone-A PID at 10 kHz: stable with one sample of delay (peak 2.78), unstable with
        # five (largest real part +50 1/s, studies/digital_delay.py), where S still peaks at 22.6
        ({**ZONE_A, "digital": {"sample_rate": 1e4, "delay_samples": 1}}, False),
        ({**ZONE_A, "digital": {"sample_rate": 1e4, "delay_samples": 5}}, True),
        # a continuous PD behind a 1.6 kHz low-pass: unstable (+2.4 1/s, guide/sensitivity.md)
        ({"controller": {"kind": "transfer_function", "numerator": [1.5519, 16380.9],
                         "denominator": [1.0e-4, 1.0]}}, True),
    ],
)  # fmt: skip
def test_sensitivity_warns_where_the_loop_is_unstable(tmp_path, bearing, unstable):
    r = CliRunner().invoke(app, ["sensitivity", _system(tmp_path, **bearing), "--json"])
    assert r.exit_code == 0, r.output
    assert len(json.loads(r.stdout)["channels"]) == 2  # the JSON stays one object
    assert ("the levitated loop is UNSTABLE" in r.stderr) == unstable


def test_modes_says_its_table_is_the_continuous_design_for_a_digital_controller(tmp_path):
    note = "the modes listed are the digital controllers' continuous designs'"
    digital = {**ZONE_A, "digital": {"sample_rate": 1e4, "delay_samples": 1}}
    r = CliRunner().invoke(app, ["modes", _system(tmp_path, **digital)])
    assert r.exit_code == 0 and note in r.output, r.output
    assert "least damping ratio 0.3915" in r.stdout  # the sampled loop's, not the table's 0.4942
    r = CliRunner().invoke(app, ["modes", _system(tmp_path, **ZONE_A)])
    assert r.exit_code == 0 and note not in r.output
