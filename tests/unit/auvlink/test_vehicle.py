"""Vehicle files: the bundled paper vehicle, and malformed files named field by field."""

import math
from pathlib import Path

import pytest

import auvlink
from auvlink.vehicle import SensorsSpec, VehicleFileError, load_vehicle, parse_vehicle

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


# --- ArduSub motor numbers and the battery ----------------------------------------------------

AUV_TEXT = (Path(auvlink.__file__).parent / "vehicles" / "auv.toml").read_text()


def test_bundled_thrusters_are_ardusubs_vectored_6dof_motors():
    """BlueROV2 Heavy numbering (AP_Motors6DOF, SUB_FRAME_VECTORED_6DOF): 1-4 horizontal front
    right, front left, rear right, rear left; 5-8 vertical in the same order."""
    v = load_vehicle("auv")
    assert v.frame == "vectored-6dof"
    by_motor = {t.motor: t for t in v.thrusters}
    assert sorted(by_motor) == list(range(1, 9))
    for motor, (front, right) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)] * 2, start=1):
        t = by_motor[motor]
        assert t.vertical == (motor >= 5)
        assert (math.copysign(1, t.x), math.copysign(1, t.y)) == (front, right)
    # motor 1 pushes back-right (forward factor -1, lateral +1): our front-right pushes
    # forward-left, so its positive thrust is motor 1's negative output
    assert [t.motor_direction for t in v.thrusters] == [-1, -1, 1, 1, 1, 1, 1, 1]


def _line_of(text: str, needle: str, after: str = "") -> int:
    """The line (from 1) that starts with ``needle``, the first after the text ``after``."""
    start = text.index(after) if after else 0
    lines = text[start:].splitlines()
    return (
        text[:start].count("\n") + next(i for i, s in enumerate(lines) if s.startswith(needle)) + 1
    )


@pytest.mark.parametrize(
    ("edit", "field", "words", "line_of"),
    [
        (  # front-right given the front-left motor: its direction does not match
            ('name = "front-right"\nmotor = 1', 'name = "front-right"\nmotor = 2'),
            "thrusters[0].motor",
            "pushes along",
            ("motor = 2", 'name = "front-right"'),
        ),
        (  # the motor that pushes the same way from the diagonally opposite corner
            ('name = "front-right"\nmotor = 1', 'name = "front-right"\nmotor = 4'),
            "thrusters[0].motor",
            "yaw factor",
            ("motor = 4", 'name = "front-right"'),
        ),
        (
            ('name = "vertical-front-left"\nmotor = 6', 'name = "vertical-front-left"\nmotor = 5'),
            "thrusters[5].motor",
            "roll factor",
            ("motor = 5", 'name = "vertical-front-left"'),
        ),
        (
            ('name = "rear-left"\nmotor = 4', 'name = "rear-left"\nmotor = 8'),
            "thrusters[3].motor",
            "is vertical",
            ("motor = 8", 'name = "rear-left"'),
        ),
        (
            ('name = "rear-left"\nmotor = 4', 'name = "rear-left"\nmotor = 9'),
            "thrusters[3].motor",
            "not 9",
            ("motor = 9", 'name = "rear-left"'),
        ),
        (
            ('name = "rear-left"\nmotor = 4', 'name = "rear-left"\nmotor = "four"'),
            "thrusters[3].motor",
            "motor number",
            ('motor = "four"', 'name = "rear-left"'),
        ),
        (
            ('name = "front-left"\nmotor = 2\n', 'name = "front-left"\n'),
            "thrusters[1].motor",
            "is missing",
            ("[[thrusters]]", 'name = "front-right"'),
        ),
        (
            ('frame = "vectored-6dof"', 'frame = "heavy"'),
            "thruster.frame",
            "one of vectored-6dof",
            ('frame = "heavy"', ""),
        ),
        (
            ("capacity = 60.0              # Ah", "capacity = -60.0"),
            "battery.capacity",
            "above 0",
            ("capacity = -60.0", ""),
        ),
        (
            (
                "nominal_voltage = 48.1       # V at half charge, 3.7 V a cell",
                "nominal_voltage = 60.0",
            ),
            "battery.nominal_voltage",
            "between",
            ("nominal_voltage = 60.0", ""),
        ),
        (
            (
                "internal_resistance = 0.02   # ohm: 6.8 V of sag with all eight thrusters at full",
                "internal_resistance = 0.5",
            ),
            "battery.internal_resistance",
            "sag",
            ("internal_resistance = 0.5", ""),
        ),
        (
            ("hotel_current = 2.0          # A: computer, sensors, lights", "hotel_current = nan"),
            "battery.hotel_current",
            "at most",
            ("hotel_current = nan", ""),
        ),
        (
            ("capacity = 60.0              # Ah", "capacity = 60.0\nchemistry = 1"),
            "battery.chemistry",
            "unknown field",
            ("chemistry = 1", ""),
        ),
    ],
)
def test_a_bad_motor_or_battery_is_refused_with_its_line_and_field(edit, field, words, line_of):
    old, new = edit
    assert old in AUV_TEXT
    text = AUV_TEXT.replace(old, new)
    if field == "thrusters[1].motor":
        # the second [[thrusters]] header: the table whose field is missing
        line = [i for i, s in enumerate(text.splitlines(), 1) if s == "[[thrusters]]"][1]
    else:
        needle, after = line_of
        line = _line_of(text, needle, after)
    with pytest.raises(VehicleFileError) as err:
        parse_vehicle(text, source="bad.toml")
    message = str(err.value)
    assert message.startswith(f"bad.toml:{line}: "), message
    assert field in message and words in message, message


def test_the_same_motor_twice_is_refused_at_the_second():
    twin = '\n[[thrusters]]\nname = "spare"\nmotor = 1\nx = 0.6\ny = 0.35\nangle_deg = -45.0\n'
    text = AUV_TEXT.replace("\n# Battery:", twin + "\n# Battery:")
    with pytest.raises(VehicleFileError) as err:
        parse_vehicle(text, source="bad.toml")
    line = _line_of(text, "motor = 1", 'name = "spare"')
    assert str(err.value).startswith(f"bad.toml:{line}: thrusters[8].motor: motor 1"), err.value
    assert "thrusters[0] already" in str(err.value)


def test_a_motor_without_a_frame_is_refused():
    text = GOOD.replace("x = 0.5", "x = 0.5\nmotor = 1")
    with pytest.raises(VehicleFileError, match=r"bad.toml:\d+: thrusters\[0\].motor needs"):
        parse_vehicle(text, source="bad.toml")


def test_battery_is_optional_and_its_curve_runs_empty_nominal_full():
    assert parse_vehicle(GOOD).battery is None
    b = load_vehicle("auv").battery
    assert b is not None and b.capacity_mah == 60_000.0
    assert b.open_circuit_voltage(0.0) == b.empty_voltage
    assert b.open_circuit_voltage(0.5) == pytest.approx(b.nominal_voltage)
    assert b.open_circuit_voltage(1.0) == pytest.approx(b.full_voltage)
    assert b.thruster_draw(1.0) == b.thruster_current
    assert b.thruster_draw(-0.25) == pytest.approx(b.thruster_current * 0.125)


def test_the_bundled_sensors_are_the_defaults_a_file_without_them_gets():
    assert load_vehicle("auv").sensors == SensorsSpec()
    assert parse_vehicle(GOOD).sensors == SensorsSpec()


def test_a_sensors_table_may_give_some_fields_and_keeps_the_rest():
    text = GOOD + "[sensors]\nseafloor_depth = 30.0\n[sensors.dvl]\nmax_altitude = 25\n"
    s = parse_vehicle(text).sensors
    assert s.seafloor_depth == 30.0 and s.dvl.max_altitude == 25.0
    assert s.dvl.min_altitude == SensorsSpec().dvl.min_altitude and s.imu == SensorsSpec().imu


@pytest.mark.parametrize(
    ("edit", "field", "words"),
    [
        (("noise = 0.02                   # m/s per axis", "noise = -0.02"), "sensors.dvl.noise",
         "from 0 to 1 m/s"),
        (("min_altitude = 0.05", "min_altitude = 60.0"), "sensors.dvl.min_altitude",
         "below max_altitude"),
        (("hard_iron = [25.0, -15.0, 40.0]", "hard_iron = [25.0, -15.0]"),
         "sensors.compass.hard_iron", "three numbers"),
        (("hard_iron = [25.0, -15.0, 40.0]", "hard_iron = [25.0, -15.0, nan]"),
         "sensors.compass.hard_iron", "-2000 to 2000 mGauss"),
        (("satellites = 10", "satellites = 10.5"), "sensors.gps.satellites", "whole number"),
        (("rate = 1.0                     # Hz", "rate = 0.0"), "sensors.usbl.rate", "from 0.01"),
        (("sound_speed = 1500.0", 'sound_speed = "fast"'), "sensors.usbl.sound_speed",
         "a number"),
        (("seafloor_depth = 80.0", "seafloor_depth = 0.0"), "sensors.seafloor_depth",
         "above 0"),
        (("[sensors.gps]", "[sensors.gps]\nantenna = 1"), "sensors.gps.antenna", "unknown field"),
        (("[sensors.gps]", "[sensors.sonar]\n[sensors.gps]"), "sensors.sonar", "unknown field"),
    ],
)  # fmt: skip
def test_a_bad_sensor_field_is_refused_with_its_line_and_field(edit, field, words):
    old, new = edit
    assert old in AUV_TEXT
    text = AUV_TEXT.replace(old, new, 1)
    with pytest.raises(VehicleFileError) as err:
        parse_vehicle(text, source="bad.toml")
    message = str(err.value)
    needle = next(n for n in new.splitlines() if field.rsplit(".", 1)[-1] in n)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.startswith(needle))
    assert message.startswith(f"bad.toml:{line}: "), message
    assert field in message and words in message, message
