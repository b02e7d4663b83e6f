"""Compiled kernels' disk caches can never be stale (armcontrol.jit).

numba keys a cached function on its own file only, so a caller whose callee (in another file)
was edited would reload the old machine code. armcontrol's locator keys every kernel on its
file and every armcontrol module it imports. Proof: a copy of the package is run in fresh
processes sharing one cache directory; the second run loads the law from the cache, and after
an edit of a callee in another file (the friction kernel, called by computed torque) the next
run computes the new result.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import armcontrol
from armcontrol.jit import dependency_files

SCRIPT = """
import json, numpy as np
from armcontrol.control import ComputedTorquePD
from armcontrol.control.base import Measurement
from armcontrol.control.computed_torque import computed_torque_law
from armcontrol.model.arms import get
from armcontrol.trajectory.reference import Reference
arm = get("two_link")
ctl = ComputedTorquePD.create(arm, 100.0, 20.0)
m = Measurement(q=np.array([0.1, 0.2]), qd=np.array([0.3, -0.4]))
r = Reference(q=np.zeros(2), qd=np.zeros(2), qdd=np.zeros(2))
tau = ctl.torque(0.0, m, r, np.zeros(0))
hits = sum(computed_torque_law.stats.cache_hits.values())
print(json.dumps({"tau": tau.tolist(), "hits": hits}))
"""


def run(package_root: Path, cache: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(package_root), "ARMCONTROL_CACHE_DIR": str(cache)}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_editing_a_callee_in_another_file_invalidates_the_callers_cache(tmp_path):
    root = tmp_path / "pkg"
    shutil.copytree(
        Path(armcontrol.__file__).parent, root / "armcontrol",
        ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"),
    )  # fmt: skip
    cache = tmp_path / "cache"
    first = run(root, cache)
    second = run(root, cache)
    assert first["hits"] == 0 and second["hits"] >= 1  # the cache is used
    assert second["tau"] == first["tau"]
    kernels = root / "armcontrol" / "model" / "kernels.py"
    text = kernels.read_text()
    old = "out[i] += chain[i, VISCOUS] * qd[i] + chain[i, COULOMB] * s"
    if old not in text:
        old = "out[i] += chain[i, 24] * qd[i] + chain[i, 25] * s"
    assert old in text
    kernels.write_text(text.replace(old, old + " + 1000.0"))
    third = run(root, cache)
    assert third["hits"] == 0
    for a, b in zip(third["tau"], first["tau"], strict=True):
        assert a == pytest.approx(b + 1000.0, abs=1e-9)


def test_the_dependency_closure_follows_imports_across_files():
    here = Path(armcontrol.__file__).parent
    names = {p.relative_to(here).as_posix() for p in dependency_files(here / "control/pd.py")}
    assert {"control/pd.py", "control/law.py", "control/base.py", "jit.py"} <= names
    names = {
        p.relative_to(here).as_posix()
        for p in dependency_files(here / "control/computed_torque.py")
    }
    assert "model/kernels.py" in names


def test_the_import_index_gives_what_parsing_gives_and_sees_an_edit(tmp_path, monkeypatch):
    """The closure's import lists come from ``imports.json`` when a file's text is unchanged;
    an edited text is parsed again; a damaged index is ignored."""
    from armcontrol import jit

    monkeypatch.setenv("ARMCONTROL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(jit, "_INDEX", jit._ImportIndex())
    path = Path(jit.__file__).parent / "control" / "computed_torque.py"
    data = path.read_bytes()
    parsed = jit._statements(path, data)
    assert jit._INDEX.statements(path, data) == (parsed[0], [tuple(p) for p in parsed[1]])
    jit._INDEX.save()
    index = tmp_path / "numba" / "imports.json"
    assert str(path) in json.loads(index.read_text())["files"]
    monkeypatch.setattr(jit, "_INDEX", jit._ImportIndex())  # a new process: read from the file
    monkeypatch.setattr(jit, "_statements", lambda *a: pytest.fail("parsed again"))
    assert jit._INDEX.statements(path, data) == (parsed[0], [tuple(p) for p in parsed[1]])
    assert ["armcontrol.jit.kernel", "armcontrol.jit"] in parsed[1]  # `from ..jit import kernel`
    monkeypatch.undo()
    monkeypatch.setenv("ARMCONTROL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(jit, "_INDEX", jit._ImportIndex())
    edited = data + b"\nimport armcontrol.lazy\n"
    assert "armcontrol.lazy" in jit._INDEX.statements(path, edited)[0]
    index.write_text("{not json")
    monkeypatch.setattr(jit, "_INDEX", jit._ImportIndex())
    assert jit._INDEX.statements(path, data) == (parsed[0], [tuple(p) for p in parsed[1]])
