"""`armcontrol example`: lists the examples, writes the figures, prints the verdict."""

import pytest

from armcontrol.cli import main

pytestmark = pytest.mark.book


def test_list(capsys):
    assert main(["example", "--list"]) == 0
    out = capsys.readouterr().out
    assert "4.4-1" in out and "4.5-1" in out


@pytest.mark.slow
def test_example_writes_figures_and_verdict(tmp_path, capsys):
    assert main(["example", "4.4-1", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Statements of the book" in out and "REPRODUCED" in out
    for name in ("tracking.png", "errors.png", "torques.png"):
        path = tmp_path / name
        assert path.stat().st_size > 1000 and path.read_bytes()[:4] == b"\x89PNG"
        assert str(path) in out


def test_unknown_example_refused():
    with pytest.raises(SystemExit, match="unknown example '9.9-9'"):
        main(["example", "9.9-9"])
