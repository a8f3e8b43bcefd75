"""Vehicle files: the bundled paper vehicle, and malformed files named field by field."""

import math

import pytest

from auvlink.vehicle import VehicleFileError, load_vehicle, parse_vehicle

GOOD = """
name = "test"
[mass]
m11 = 215.0
m22 = 265.0
m33 = 265.0
m44 = 80.0
[damping]
d11 = [70.0, 100.0]
d22 = [100.0, 200.0]
d33 = [100.0, 200.0]
d44 = [50.0, 100.0]
[[thrusters]]
x = 0.5
y = 0.0
"""


def test_bundled_vehicle_is_the_papers_table_2():
    v = load_vehicle("auv")
    assert (v.m11, v.m22, v.m33, v.m44) == (215.0, 265.0, 265.0, 80.0)
    assert (v.d11.linear, v.d11.quadratic) == (70.0, 100.0)
    assert v.d22.at(0.5) == pytest.approx(200.0)
    assert v.d44.at(-1.0) == pytest.approx(150.0)
    assert v.physics_rate >= 400.0
    assert len(v.thrusters) == 8 and sum(t.vertical for t in v.thrusters) == 4


def test_paper_perturbation_scales_the_named_parameters_only():
    v = load_vehicle("auv").scaled(m11=1.2, m33=1.2, d11=1.2, d33=1.2)
    assert v.m11 == pytest.approx(258.0) and v.m22 == 265.0
    assert v.d11.at(1.0) == pytest.approx(1.2 * 170.0)
    assert v.d22.at(1.0) == pytest.approx(300.0)


def test_unlimited_copy_removes_thrust_limits_and_lag():
    v = load_vehicle("auv").unlimited()
    assert all(math.isinf(t.max_thrust) for t in v.thrusters)
    assert v.thruster_time_constant == 0.0


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("m11 = 215.0", "m11 = -1.0"), "m11"),
        (("m44 = 80.0", "m44 = 0"), "m44"),
        (("m22 = 265.0", 'm22 = "heavy"'), "mass.m22"),
        (("d33 = [100.0, 200.0]", "d33 = [100.0]"), "damping.d33"),
        (("d11 = [70.0, 100.0]", "d11 = [70.0, -5.0]"), "d11.quadratic"),
        (("[mass]", "[masses]"), "masses"),
        (("x = 0.5", "x = 0.5\nthrust = 3"), "thrusters[0].thrust"),
        (("y = 0.0", ""), "thrusters[0].y"),
        (("m33 = 265.0", "m33 = 265.0\nm55 = 1"), "mass.m55"),
        (("[damping]", "[damping"), "not valid TOML"),
    ],
)
def test_malformed_file_names_the_field(edit, field):
    text = GOOD.replace(*edit)
    with pytest.raises(VehicleFileError, match=field.replace("[", r"\[").replace("]", r"\]")):
        parse_vehicle(text, source="bad.toml")


def test_unknown_vehicle_name_is_a_clear_error(tmp_path):
    with pytest.raises(VehicleFileError, match="no vehicle 'submarine'"):
        load_vehicle("submarine")
    path = tmp_path / "v.toml"
    path.write_text(GOOD)
    assert load_vehicle(path).name == "test"


def test_a_file_that_is_not_utf8_text_is_a_clear_error(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(GOOD.replace('"test"', '"caf\xe9"').encode("latin-1"))
    with pytest.raises(VehicleFileError, match=r"latin1.toml: not a UTF-8 text file \(byte \d+"):
        load_vehicle(path)
