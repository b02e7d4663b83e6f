"""What a user meets at the command line besides a run (issue 12): `model` on a URDF tree with
its options, no command at all, the example list and the labels of a verdict."""

from __future__ import annotations

import re
from importlib import resources

import numpy as np
import pytest

from armcontrol.cli import EXIT_INVALID, EXIT_OK, _describe, main
from armcontrol.examples.result import ExampleResult, Statement
from armcontrol.model import gravity
from armcontrol.model.arms import get
from armcontrol.model.urdf import load_urdf

TWO_LINK_URDF = str(resources.files("armcontrol.data").joinpath("urdf", "two_link.urdf"))
GRIPPER = "tests/data/urdf/arm6_gripper.urdf"


def printed_vector(out: str, label: str) -> np.ndarray:
    text = out.split(f"{label} =\n", 1)[1].split("]", 1)[0].strip("[ \n")
    return np.array([float(v) for v in text.split()])


def test_model_of_a_urdf_takes_the_gravity_of_its_plane(capsys):
    """two_link.urdf is the named arm written as URDF: in the x-y plane with gravity along −y,
    its G(q) is the named arm's."""
    assert main(["model", TWO_LINK_URDF, "--q", "0.3 -0.5"]) == EXIT_OK
    assert np.all(printed_vector(capsys.readouterr().out, "G(q)") == 0.0)  # URDF: z-up gravity
    assert main(["model", TWO_LINK_URDF, "--q", "0.3 -0.5", "--gravity", "0,-9.8,0"]) == EXIT_OK
    shown = printed_vector(capsys.readouterr().out, "G(q)")
    expected = gravity(get("two_link"), np.array([0.3, -0.5]))
    np.testing.assert_allclose(shown, expected, rtol=1e-4)
    assert np.all(np.abs(expected) > 1.0)


def test_model_of_a_branching_urdf_says_which_option_picks_the_chain(capsys):
    with pytest.raises(SystemExit) as refused:
        main(["model", GRIPPER])
    assert refused.value.code == EXIT_INVALID
    message = str(refused.value)
    assert "pass --tip-link one of the leaves" in message and "tip_link=" not in message
    assert main(["model", GRIPPER, "--tip-link", "tool0"]) == EXIT_OK
    out = capsys.readouterr()
    assert "6 joints" in out.out
    assert "armcontrol: note:" in out.err and "hang off the chain" in out.err  # the fingers
    assert "--lock gripper_joint=VALUE" in out.err and "locked_joints=" not in out.err
    assert main(["model", GRIPPER, "--tip-link", "gripper_jaw"]) == EXIT_OK
    assert "7 joints" in capsys.readouterr().out
    assert main(["model", GRIPPER, "--tip-link", "tool0", "--lock", "gripper_joint=0.4"]) == 0
    out = capsys.readouterr()
    assert "6 joints" in out.out and "hang off" not in out.err  # the fingers are kept, locked
    with pytest.warns(UserWarning, match="ignored what the URDF spec does not define"):
        locked = load_urdf(GRIPPER, tip_link="tool0", locked_joints={"gripper_joint": 0.4})
    assert f"{locked.links[-1].mass:.4g}" in out.out


def test_model_refuses_nan_and_misplaced_options_naming_them():
    for argv, words in [
        (["model", "puma560", "--q", "nan 0 0 0 0 0"], "--q must be 6 finite numbers"),
        (["model", "two_link", "--gravity", "0 -9.8 0"], "--gravity applies to a .urdf file"),
        (["model", GRIPPER, "--lock", "gripper_joint"], "--lock must be JOINT=VALUE"),
        (["model", GRIPPER, "--tip-link", "nowhere"], "tip_link 'nowhere' is not a link"),
    ]:
        with pytest.raises(SystemExit) as refused:
            main(argv)
        assert refused.value.code == EXIT_INVALID and words in str(refused.value), argv


def test_no_command_prints_the_help_and_exits_2(capsys):
    assert main([]) == EXIT_INVALID
    err = capsys.readouterr().err
    assert "usage: armcontrol" in err and "exit status:" in err and "130" in err


def test_the_example_list_is_aligned_and_free_of_working_notes(capsys):
    assert main(["example", "--list"]) == EXIT_OK
    rows = capsys.readouterr().out.splitlines()
    starts = {re.search(r"\s\s(?=\S)", row).end() for row in rows}
    assert len(starts) == 1  # every description starts in the same column
    text = "\n".join(rows)
    for note in ("notes-ch4.md", "notes §", "; lost", "表", "Example 4.4-1:"):
        assert note not in text


@pytest.mark.parametrize(
    "doc, shown",
    [
        (
            "Example 4.4-1: simulation of PD computed-torque control (book §4.4, notes-ch4.md §2).",
            "simulation of PD computed-torque control (book §4.4)",
        ),
        (
            "Example 4.4-2: PID computed-torque control of the two-link arm (book §4.4.2; lost).",
            "PID computed-torque control of the two-link arm (book §4.4.2)",
        ),
        (
            "Example 4.4-3: the PD-gravity controller (book §4.4.5, notes §2, §1.3 C5).",
            "the PD-gravity controller (book §4.4.5)",
        ),
        ("Example 6.3-1: Slotine–Li (book §6.3, 表 6.2).", "Slotine–Li (book §6.3, table 6.2)"),
        ("Example 7.2-2: the RCL (表 7.2.2, rebuilt).", "the RCL (table 7.2.2)"),
    ],
)
def test_an_example_description_drops_the_working_notes(doc, shown):
    assert _describe(doc) == shown


def outcome(example: str) -> ExampleResult:
    return ExampleResult(
        example=example,
        title="t",
        results={},
        metrics=[],
        statements=[
            Statement("a claim of the text", "book", True, "1"),
            Statement("our own number", "own", True, "2"),
            Statement("another own number", "own", False, "3"),
        ],
    )


def test_own_checks_are_labelled_as_such_and_the_paper_is_the_paper():
    book = outcome("4.4-1").verdict
    assert "[REPRODUCED] a claim of the text" in book
    assert "[OWN CHECK OK] our own number" in book
    assert "[OWN CHECK NOT REPRODUCED] another own number" in book
    assert "Statements of the book" in book and "1 of 1 statements of the book" in book
    paper = outcome("ts-4.1").verdict
    assert "Statements of the paper" in paper and "book" not in paper
