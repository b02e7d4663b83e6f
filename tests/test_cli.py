"""The command line: the README's main job and clear refusals."""

import subprocess
import sys

import pytest

from armcontrol.cli import main


def test_model_report_prints_table_inertia_and_gravity(capsys):
    assert main(["model", "puma560"]) == 0
    out = capsys.readouterr().out
    assert "RRRRRR" in out and "M(q) =" in out and "G(q) =" in out
    # Corke's gravload(qn) for this parameter set: [0, 31.6399, 6.0351, 0, 0.0283, 0]
    assert "31.63988" in out and "6.03514" in out


def test_model_at_a_given_configuration(capsys):
    assert main(["model", "puma560", "--q", "0 0 0 0 0 0"]) == 0
    assert "at q = [0. 0. 0. 0. 0. 0.]" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["model", "nosucharm"], "unknown arm 'nosucharm'"),
        (["model", "puma560", "--q", "0 0"], "--q must be 6 numbers"),
        (["model", "puma560", "--q", "a b"], "--q must be 6 numbers"),
    ],
)
def test_bad_arguments_are_refused_clearly(argv, message):
    with pytest.raises(SystemExit) as err:
        main(argv)
    assert message in str(err.value)


def test_help_is_fast_and_does_not_load_numba():
    code = "import sys, armcontrol.cli as c; c.build_parser(); print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_model_list_prints_each_arm_with_its_description_and_source(capsys):
    from armcontrol.model.arms import ARMS, DESCRIPTIONS

    assert set(DESCRIPTIONS) == set(ARMS)
    assert main(["model", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(ARMS)
    for line in lines:
        name = line.split()[0]
        what, source = DESCRIPTIONS[name]
        assert line == f"{name:14s} {what} — {source}"
        assert ARMS[name] not in line  # not the "module:function" target
