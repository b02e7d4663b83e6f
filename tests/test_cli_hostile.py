"""Hostile input at every entry point: malformed and extreme TOML jobs, URDF files and command
lines. For every one the command line exits with a documented status (never the internal-error
one), names the field it refuses, and prints no Python traceback (issue 12).

The commands run in this process (`main(argv)`, stdout and stderr captured); nothing here
simulates: a job is only validated, a URDF only modelled. A fixed, modest example count keeps
the suite to a few seconds per property.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import warnings

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armcontrol.cli import EXIT_CODES, EXIT_INTERNAL, EXIT_INVALID, EXIT_OK, main

HOSTILE = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

BASE = {
    "robot": {"arm": "two_link"},
    "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
    "reference": {"type": "sinusoid", "amplitude": 0.3, "period": 2.0},
    "simulation": {"duration": 0.2, "period": 0.002, "substeps": 4},
    "outputs": {"folder": "out", "figures": ["tracking"]},
}


def run_cli(argv) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``main(argv)``; an exception escaping it fails the test
    (that is the traceback a user would see)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        with warnings.catch_warnings():
            warnings.simplefilter("always")  # every warning reaches stderr, as it is shown
            try:
                code = main(list(argv))
            except SystemExit as exc:  # argparse, and the refusals of the model command
                code = exc.code if isinstance(exc.code, int) else 1
    return code, out.getvalue(), err.getvalue()


def assert_clean(code: int, err: str) -> None:
    assert code in EXIT_CODES, (code, err)
    assert code != EXIT_INTERNAL, err
    assert "Traceback" not in err, err
    assert not re.search(r"\.py:\d+: \w*Warning", err), err  # no Python warning dump


# --- TOML jobs -------------------------------------------------------------------------------
HOSTILE_VALUES = st.one_of(
    st.sampled_from(
        [
            math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-308, 0.0, -1.0, -0.0, 0, -7,
            2**63 - 1, True, False, "", "x", "../../etc", [], [[]], [1.0], [1.0, 2.0, 3.0],
            [[1.0, 2.0], [3.0]], [[1.0, 5.0], [5.0, 1.0]], [math.nan, 1.0], {}, {"a": 1},
            [True, False], ["a", "b"],
        ]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.text(max_size=8),
)  # fmt: skip

PATHS = [
    ("robot", "arm"), ("robot", "urdf"), ("robot", "options"), ("robot", "tip_link"),
    ("robot", "gravity"), ("robot", "payload"), ("controller", "type"), ("controller", "kp"),
    ("controller", "kv"), ("controller", "model"), ("controller", "allow_unstable"),
    ("reference", "type"), ("reference", "amplitude"), ("reference", "period"),
    ("reference", "center"), ("simulation", "duration"), ("simulation", "period"),
    ("simulation", "substeps"), ("simulation", "method"), ("simulation", "state_bound"),
    ("simulation", "q0"), ("simulation", "output_interval"), ("simulation", "sensors"),
    ("simulation", "actuation"), ("outputs", "folder"), ("outputs", "figures"),
    ("outputs", "result"), ("outputs", "unknown_key"), ("extra_section", "key"),
]  # fmt: skip


def _job(mutations) -> dict:
    job = {k: dict(v) for k, v in BASE.items()}
    for (section, key), value in mutations:
        job.setdefault(section, {})
        if value is None:
            job[section].pop(key, None)
        else:
            job[section][key] = value
    return job


def _toml(job: dict) -> str | None:
    try:
        return tomli_w.dumps(job)
    except (TypeError, ValueError):  # not representable in TOML (e.g. a mixed-type array)
        return None


mutation = st.tuples(st.sampled_from(PATHS), st.one_of(st.none(), HOSTILE_VALUES))
SWEEP_VALUES = [
    None, math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-308, 1e-300, 0.0, -1.0, 0, 2**63 - 1,
    True, "", "x", [], [1.0], [1.0, 2.0, 3.0], [[1.0, 5.0], [5.0, 1.0]], [math.nan, 1.0], {},
    {"a": 1},
]  # fmt: skip


def _check_job(tmp_path, mutations) -> None:
    text = _toml(_job(mutations))
    if text is None:
        return
    path = tmp_path / "job.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run_cli(["validate", str(path)])
    assert_clean(code, err)
    assert code in (EXIT_OK, EXIT_INVALID), err
    if code == EXIT_INVALID:
        named = {f"{s}.{k}" for (s, k), _ in mutations} | {s for (s, _), _ in mutations}
        named |= {k for (_, k), _ in mutations}
        assert any(name in err for name in named), (mutations, err)


@pytest.mark.slow
def test_every_field_with_every_hostile_value_is_refused_naming_it(tmp_path):
    """The exhaustive sweep: each field of the job set, one at a time, to each hostile value
    (or removed)."""
    for where in PATHS:
        for value in SWEEP_VALUES:
            _check_job(tmp_path, [(where, value)])


@pytest.mark.slow
@HOSTILE
@given(st.lists(mutation, min_size=1, max_size=3))
def test_hostile_combinations_are_refused_naming_a_field(tmp_path, mutations):
    _check_job(tmp_path, mutations)


@HOSTILE
@given(st.binary(max_size=200) | st.text(max_size=200))
def test_a_file_that_is_not_a_job_is_refused(tmp_path, content):
    path = tmp_path / "job.toml"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    code, _, err = run_cli(["validate", str(path)])
    assert_clean(code, err)
    assert code == EXIT_INVALID and "job.toml" in err


@HOSTILE
@given(st.integers(min_value=0, max_value=400))
def test_a_truncated_job_is_refused_or_valid(tmp_path, cut):
    text = tomli_w.dumps(BASE)[:cut]
    path = tmp_path / "job.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run_cli(["validate", str(path)])
    assert_clean(code, err)
    assert code in (EXIT_OK, EXIT_INVALID)


# --- URDF files ------------------------------------------------------------------------------
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "bogus"]
NUMBERS = st.one_of(
    st.sampled_from(["0", "1", "-1", "nan", "inf", "1e308", "-1e-9", "x", ""]),
    st.floats(-10, 10, allow_nan=False).map(lambda v: f"{v:g}"),
)


@st.composite
def urdf_texts(draw) -> tuple[str, list[str]]:
    """A URDF of a few links: chain, branch or loop, odd joint types, bad inertias; maybe cut
    short. Returns (text, link names)."""
    count = draw(st.integers(1, 4))
    names = [f"l{i}" for i in range(count + 1)]
    links = []
    for name in names:
        if draw(st.booleans()):
            i = [draw(NUMBERS) for _ in range(6)]
            links.append(
                f'<link name="{name}"><inertial><origin xyz="{draw(NUMBERS)} 0 0"/>'
                f'<mass value="{draw(NUMBERS)}"/><inertia ixx="{i[0]}" ixy="{i[1]}" '
                f'ixz="{i[2]}" iyy="{i[3]}" iyz="{i[4]}" izz="{i[5]}"/></inertial></link>'
            )
        else:
            links.append(f'<link name="{name}"/>')
    joints = []
    for j in range(1, count + 1):
        shape = draw(st.sampled_from(["chain", "chain", "branch", "loop", "dangling"]))
        parent = {
            "chain": names[j - 1],
            "branch": names[0],
            "loop": names[min(j + 1, count)],
            "dangling": "nowhere",
        }[shape]
        kind = draw(st.sampled_from(JOINT_TYPES))
        axis = draw(st.sampled_from(["0 0 1", "1 0 0", "0 0 0", "nan 0 1", "a b c"]))
        lo, hi = draw(NUMBERS), draw(NUMBERS)
        joints.append(
            f'<joint name="j{j}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{names[j]}"/><origin xyz="0.5 0 0" rpy="0 0 {draw(NUMBERS)}"/>'
            f'<axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" effort="10" '
            f'velocity="{draw(NUMBERS)}"/></joint>'
        )
    text = f'<robot name="hostile">{"".join(links)}{"".join(joints)}</robot>'
    if draw(st.booleans()):
        text = text[: draw(st.integers(0, len(text)))]
    return text, names


@pytest.mark.slow
@HOSTILE
@given(urdf_texts())
def test_a_hostile_urdf_is_refused_cleanly_by_model_and_by_a_job(tmp_path, drawn):
    text, names = drawn
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(text, encoding="utf-8")
    code, _, err = run_cli(["model", str(urdf)])
    assert_clean(code, err)
    assert code in (EXIT_OK, EXIT_INVALID)
    if code == EXIT_INVALID:
        assert str(urdf) in err, err  # the file is named, then what is wrong in it
    code, _, err = run_cli(["model", str(urdf), "--tip-link", names[-1]])
    assert_clean(code, err)
    job = _job([(("robot", "arm"), None), (("robot", "urdf"), "arm.urdf")])
    (tmp_path / "job.toml").write_text(tomli_w.dumps(job), encoding="utf-8")
    code, _, err = run_cli(["validate", str(tmp_path / "job.toml")])
    assert_clean(code, err)
    assert code in (EXIT_OK, EXIT_INVALID)
    if code == EXIT_INVALID:
        assert "robot.urdf" in err or "controller" in err or "reference" in err, err


#: (owner, tag, attribute, whether it is a vector, whether inf is allowed) of a valid arm's
#: numbers; :func:`planted_urdf` spoils one of them.
SLOTS = [
    ("link 'l1'", "origin", "xyz", True, False),
    ("link 'l1'", "mass", "value", False, False),
    ("link 'l1'", "inertia", "ixx", False, False),
    ("link 'l2'", "inertia", "iyz", False, False),
    ("joint 'j1'", "origin", "rpy", True, False),
    ("joint 'j2'", "origin", "xyz", True, False),
    ("joint 'j1'", "axis", "xyz", True, False),
    ("joint 'j2'", "limit", "lower", False, True),
    ("joint 'j1'", "limit", "velocity", False, True),
    ("joint 'j2'", "dynamics", "damping", False, False),
]
VECTOR_BAD = ["", "x", "1 2", "1 2 3 4", "nan 0 0", "a b c", "0 inf 0", "1,2,3"]
SCALAR_BAD = ["", "x", "nan", "1 2", "inf", "-inf", "1e", "0x10"]


def _arm_urdf(values: dict) -> str:
    """A valid two-link chain with the numbers of ``values`` ((owner, tag, attribute) → text)."""

    def v(owner, tag, attribute, default):
        return values.get((owner, tag, attribute), default)

    links = "".join(
        f'<link name="{name}"><inertial>'
        f'<origin xyz="{v(f"link {name!r}", "origin", "xyz", "0.5 0 0")}"/>'
        f'<mass value="{v(f"link {name!r}", "mass", "value", "1")}"/>'
        f'<inertia ixx="{v(f"link {name!r}", "inertia", "ixx", "0.1")}" ixy="0" ixz="0" iyy="0.1" '
        f'iyz="{v(f"link {name!r}", "inertia", "iyz", "0")}" izz="0.1"/></inertial></link>'
        for name in ("l1", "l2")
    )
    joints = "".join(
        f'<joint name="{j}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{v(f"joint {j!r}", "origin", "xyz", "1 0 0")}" '
        f'rpy="{v(f"joint {j!r}", "origin", "rpy", "0 0 0")}"/>'
        f'<axis xyz="{v(f"joint {j!r}", "axis", "xyz", "0 0 1")}"/>'
        f'<limit lower="{v(f"joint {j!r}", "limit", "lower", "-3")}" upper="3" effort="10" '
        f'velocity="{v(f"joint {j!r}", "limit", "velocity", "5")}"/>'
        f'<dynamics damping="{v(f"joint {j!r}", "dynamics", "damping", "0.1")}"/></joint>'
        for j, parent, child in (("j1", "base", "l1"), ("j2", "l1", "l2"))
    )
    return f'<robot name="planted"><link name="base"/>{links}{joints}</robot>'


@st.composite
def planted_urdf(draw):
    """(URDF text, the spoiled slot, its bad text): one number of a valid arm made malformed."""
    slot = draw(st.sampled_from(SLOTS))
    owner, tag, attribute, vector, inf_ok = slot
    bad = [b for b in (VECTOR_BAD if vector else SCALAR_BAD) if not (inf_ok and "inf" in b)]
    text = draw(st.sampled_from(bad))
    return _arm_urdf({(owner, tag, attribute): text}), slot, text


def test_the_planted_arm_is_valid_unspoiled(tmp_path):
    (tmp_path / "arm.urdf").write_text(_arm_urdf({}), encoding="utf-8")
    code, _, err = run_cli(["model", str(tmp_path / "arm.urdf")])
    assert code == EXIT_OK, err


@HOSTILE
@given(planted_urdf())
def test_a_malformed_urdf_number_is_refused_naming_file_element_attribute_and_value(
    tmp_path, drawn
):
    text, (owner, tag, attribute, _, _), bad = drawn
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(text, encoding="utf-8")
    code, _, err = run_cli(["model", str(urdf)])
    assert_clean(code, err)
    assert code == EXIT_INVALID, err
    assert str(urdf) in err and owner in err and f"<{tag}>" in err, err
    assert f"{attribute} = {bad!r}" in err, err
    job = _job([(("robot", "arm"), None), (("robot", "urdf"), "arm.urdf")])
    (tmp_path / "job.toml").write_text(tomli_w.dumps(job), encoding="utf-8")
    code, _, err = run_cli(["validate", str(tmp_path / "job.toml")])
    assert code == EXIT_INVALID and "robot.urdf" in err and f"{attribute} = {bad!r}" in err, err


@pytest.mark.parametrize(
    "text, words",
    [
        ('<robot name="r"><link name="a"/><link name="b"/><link name="c"/><joint name="j" '
         'type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>',
         "links 'a', 'c' are the child of no joint"),
        ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="bogus">'
         '<parent link="a"/><child link="b"/></joint></robot>',
         "joint 'j': type = 'bogus': must be one of revolute"),
        ('<robot name="r"><link name="a"/><link name="b"><visual><geometry><box size="1 1"/>'
         "</geometry></visual></link></robot>",
         "link 'b' <visual>/<geometry>/<box>: size = '1 1'"),
        ('<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>'
         '<child link="a"/></joint></robot>', "a closed loop"),
    ],
)  # fmt: skip
def test_tree_and_geometry_refusals_name_the_element(tmp_path, text, words):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(text, encoding="utf-8")
    code, _, err = run_cli(["model", str(urdf)])
    assert_clean(code, err)
    assert code == EXIT_INVALID and str(urdf) in err and words in err, err


# --- command lines ---------------------------------------------------------------------------
WORDS = [
    "model", "validate", "run", "example", "puma560", "two_link", "nosucharm", "arm.urdf",
    "--q", "--list", "--show", "--out", "--tip-link", "--base-link", "--gravity", "--lock",
    "--quick", "--no-progress", "--help-me", "nan", "inf", "0 0", "1 2 3 4 5 6", "j1=nan", "x=1",
    "", "-", "--", "9.9-9", "job.toml", "0,-9.8,0", "1e308", "--version",
]  # fmt: skip


@pytest.mark.slow
@HOSTILE
@given(st.lists(st.sampled_from(WORDS) | st.text(max_size=6), max_size=6))
def test_a_hostile_command_line_is_refused_cleanly(tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    if argv[:1] in (["run"], ["example"]) and not any(a.startswith("--") for a in argv[1:2]):
        # never start a real run or example: a missing or unknown file / ID only
        argv = [argv[0], "no-such-" + (argv[1] if len(argv) > 1 else "file"), *argv[2:]]
    code, _, err = run_cli(argv)
    assert_clean(code, err)


@pytest.mark.parametrize(
    "argv, field",
    [
        (["model", "puma560", "--q", "nan 0 0 0 0 0"], "--q"),
        (["model", "puma560", "--q", "0 0"], "--q"),
        (["model", "arm.urdf", "--gravity", "0 0"], "--gravity"),
        (["model", "arm.urdf", "--lock", "j1"], "--lock"),
        (["model", "puma560", "--tip-link", "tool"], "--tip-link"),
        (["run", "job.toml", "--out", ""], "--out"),
        (["example", "4.4-1", "--out", ""], "output folder"),
        (["model", "missing.urdf"], "missing.urdf"),
        ([], "usage"),
    ],
)
def test_each_refusal_names_its_argument(tmp_path, monkeypatch, argv, field):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arm.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    (tmp_path / "job.toml").write_text(tomli_w.dumps(BASE))
    code, _, err = run_cli(argv)
    assert_clean(code, err)
    assert code == EXIT_INVALID and field in err, err
