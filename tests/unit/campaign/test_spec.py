"""Campaign specs: what a good one gives, and every kind of error named by line and field."""

from __future__ import annotations

import textwrap

import pytest

from campaign.spec import SpecError, bundled_specs, load_spec, parse_spec

GOOD = textwrap.dedent(
    """\
    name = "good"
    seed = 3
    draws = 8
    sampling = "lhs"
    duration = 20.0

    [initial]
    dx = { uniform = [-1.0, 1.0] }

    [[event]]
    at = 5.0
    type = "current"
    speed = { uniform = [0.0, 0.3] }
    towards_deg = { choice = [0.0, 90.0, 180.0] }

    [[event]]
    at = 2.0
    type = "parameters"
    scale = { m11 = { normal = [1.0, 0.1], min = 0.8, max = 1.2 }, d11 = 1.2 }
    probability = 0.5

    [gains.all]
    wc = [1.0, 2.0]
    w0 = [5.0, 10.0, 20.0]

    [gains.z]
    b0_scale = 0.9
    """
)


def test_a_good_spec_gives_its_inputs_grid_and_runs():
    spec = parse_spec(GOOD, "good.toml")
    assert [i.name for i in spec.inputs] == [
        "initial.dx",
        "event1.current.speed",
        "event1.current.towards_deg",
        "event2.parameters.present",
        "event2.parameters.scale.m11",
    ]
    assert len(spec.gain_points) == 6
    assert spec.runs == 8 * 6 * 2
    assert set(spec.swept_axes) == {("all", "wc"), ("all", "w0")}
    assert spec.gain_points[0].values == (
        ("all", "wc", 1.0),
        ("all", "w0", 5.0),
        ("z", "b0_scale", 0.9),
    )


def test_the_digest_follows_the_text():
    a = parse_spec(GOOD, "good.toml")
    assert parse_spec(GOOD, "good.toml").digest == a.digest
    assert parse_spec(GOOD.replace("seed = 3", "seed = 4"), "good.toml").digest != a.digest


def test_the_bundled_campaign_is_the_papers_robustness_set_drawn():
    assert "paper-robustness-mc" in bundled_specs()
    spec = load_spec("paper-robustness-mc")
    assert spec.draws == 1000 and spec.controllers == ("ladrc", "pid")
    names = [i.name for i in spec.inputs]
    for wanted in ("scale.m11", "scale.m33", "scale.d11", "scale.d33", "current.speed",
                   "displacement.dz", "nav-noise.x"):  # fmt: skip
        assert any(n.endswith(wanted) for n in names), wanted
    heave = next(i for i in spec.inputs if i.name.endswith("displacement.dz"))
    assert heave.distribution.params[0] < 15.0 < heave.distribution.params[1]


BASE = 'name = "bad"\nduration = 10.0\n'
EV = BASE + "[[event]]\nat = 1.0\n"  # an event table from line 3, its type on line 5

# (spec text, line of the error, words the message must hold)
ERRORS = [
    ("draws = [\n", None, "not valid TOML"),
    (BASE + "colour = 3\n", 3, "field colour: unknown"),
    (BASE + "seed = -1\n", 3, "field seed: must be an integer >= 0"),
    (BASE + "draws = 0\n", 3, "field draws: must be an integer >= 1"),
    (BASE + 'sampling = "grid"\n', 3, "field sampling: must be one of random, lhs, sobol"),
    (BASE + 'controllers = ["ladrc", "mpc"]\n', 3, "field controllers"),
    ('name = "bad"\nduration = -5.0\n', 2, "field duration: must be above 0 s"),
    (BASE + 'mission = "lawnmower"\n', 3, "field mission: must be one of spiral, eq36"),
    (BASE + 'vehicle = "submarine"\n', 3, "field vehicle: no vehicle 'submarine'"),
    (BASE + 'scenario = "nowhere"\n', 3, "field scenario: no scenario 'nowhere'"),
    ('name = "a b"\n', 1, "field name: must be letters"),
    (BASE + "[initial]\ndroll = 1.0\n", 4, "field initial.droll: is not an offset"),
    (BASE + '[initial]\ndx = "far"\n', 4, "field initial.dx: must be a number or a distribution"),
    (EV + 'type = "storm"\n', 5, "event 1 (storm), field type: must be one of"),
    (EV + 'type = "current"\nprobability = 1.5\n', 6,
     "event 1 (current), field probability: must be in (0, 1]"),
    (EV + 'type = "current"\nnorth = { gamma = [1, 2] }\n', 6, "event 1 (current), field north: "
     "unknown distribution 'gamma': one of uniform, normal, loguniform, choice"),
    (EV + 'type = "parameters"\nscale = { m11 = { gauss = [1, 0.1], min = 0.8 } }\n', 6,
     "field scale.m11: unknown distribution 'gauss': one of uniform, normal"),
    (EV + 'type = "parameters"\nscale = { m11 = [1.0, 1.2] }\n', 6,
     "field scale.m11: must be a number, got [1.0, 1.2]"),  # a list, not a distribution
    (BASE + "[initial]\ndx = { unifrom = [0, 1] }\n", 4,
     "field initial.dx: unknown distribution 'unifrom': one of uniform"),
    (EV + 'type = "nav-noise"\nx = { normal = [0.01, 0.01], min = -0.01 }\n', 6,
     "(a draw of normal [0.01, 0.01] truncated to [-0.01, inf] reaches -0.01)"),
    (EV + 'type = "current"\nnorth = { uniform = [0, 1], choice = [1] }\n',
     6, "event 1 (current), field north: give one distribution"),
    (EV + 'type = "current"\nnorth = { uniform = [0.3, 0.1] }\n', 6,
     "field north.uniform: needs low < high"),
    (EV + 'type = "current"\nnorth = { normal = [0.0, 0.0] }\n', 6,
     "field north.normal: needs a standard deviation above 0"),
    (EV + 'type = "current"\nnorth = { loguniform = [0.0, 1.0] }\n', 6,
     "field north.loguniform: needs 0 < low < high"),
    (EV + 'type = "current"\nnorth = { choice = [] }\n', 6,
     "field north.choice: must be a non-empty list"),
    (EV + 'type = "current"\nnorth = { uniform = [1.0] }\n', 6,
     "field north.uniform: must be two finite numbers"),
    (EV + 'type = "current"\nnorth = { normal = [1.0, 0.1], min = 2.0 }\n',
     6, "mean 1 is outside [min, max]"),
    (EV + 'type = "nav-noise"\nx = { uniform = [-0.01, 0.02] }\n', 6,
     "event 1 (nav-noise), field x: must be at least 0, got -0.01 (a draw of uniform"),
    (EV + 'type = "parameters"\n\n[event.scale]\nm11 = { uniform = [0.5, 1.5] }\n'
     "d11 = { uniform = [-0.5, 1.0] }\n", 9, "field scale.d11: must be above 0, got -0.5"),
    (EV + 'type = "thruster-fault"\nthruster = { choice = ["front-right", "aft"] }\n',
     6, "field thruster: no thruster 'aft'"),
    (EV + 'type = "current"\n\n[[event]]\nat = 2.0\ntype = "current"\nwest = 0.1\n',
     10, "event 2 (current), field west: is not a field of a current event"),
    (BASE + '[[event]]\nat = { uniform = [-5.0, 5.0] }\ntype = "current"\n', 4,
     "field at: must be at least 0, got -5"),
    (BASE + "[gains.roll]\nwc = 1.0\n", 3, "field gains.roll: is not an axis"),
    (BASE + "[gains.x]\nkp = 1.0\n", 4, "field gains.x.kp: is not a gain"),
    (BASE + "[gains.x]\nwc = [1.0, -2.0]\n", 4, "field gains.x.wc: must be above 0"),
    (BASE + "[gains.x]\nwc = []\n", 4, "must list at least one value"),
    (BASE + "[gains.x]\nwc = [1.0, 1.0]\n", 4, "lists a value twice"),
    (BASE + "[gains.all]\nb0 = 0.01\n", 4, "field gains.all.b0: b0 differs per axis"),
    (BASE + "[gains.all]\nwc = [1.0, 2.0]\n[gains.x]\nwc = 3.0\n", 6,
     "field gains.x.wc: is also given under gains.all"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "line", "words"), ERRORS, ids=[e[2][:40] for e in ERRORS])
def test_every_kind_of_error_names_its_line_and_field(text, line, words):
    with pytest.raises(SpecError) as err:
        parse_spec(text, "bad.toml")
    message = str(err.value)
    assert "\n" not in message
    assert words in message
    if line is not None:
        assert message.startswith(f"bad.toml:{line}: "), message


def test_a_missing_spec_names_the_bundled_ones(tmp_path):
    with pytest.raises(SpecError, match="paper-robustness-mc"):
        load_spec(tmp_path / "nothing.toml")


def test_a_base_scenario_beside_the_spec_is_found(tmp_path):
    (tmp_path / "mine.toml").write_text('[[event]]\nat = 1.0\ntype = "current"\neast = 0.1\n')
    spec_file = tmp_path / "spec.toml"
    spec_file.write_text('scenario = "mine.toml"\nduration = 5.0\n')
    spec = load_spec(spec_file)
    assert spec.base is not None and len(spec.base.events) == 1
    assert spec.name == "spec"
