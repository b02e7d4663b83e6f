"""A worked example as a declaration: its runs, its measurements and its claims, read by one runner.

An :class:`Example` says what to simulate and what to check, nothing procedural:

* ``runs``: :class:`Run` ``(key, simulate, label)``, each one simulation; ``key`` is the stable
  name the claims, the tests and the figure folders use (``outcome.results[key]``), ``label`` the
  text the metrics table and figures show;
* ``measure``: the quantities the claims and metrics read, computed once from the runs
  (``measure(m) -> dict``; ``m`` holds ``m.runs[key]`` and ``m.quick``);
* ``claims``: :class:`Claim` ``(key, text, source, predicate)``; ``predicate(m)`` returns
  ``(holds, measured)``, whether the claim holds and the evidence as text (the verdict prints it:
  measured numbers live there, never in docstrings);
* ``metrics``: :class:`Metric` ``(row, quantity, value)`` rows of the table;
* ``notes`` and ``figures`` (``figures(m, folder) -> [paths]``);
* ``batch`` (optional): ``batch(runs, quick) -> {key: Result}`` runs them all at once, e.g. as
  one batch on worker processes (:func:`armcontrol.sim.batch.run_batch`), instead of one by one.

:func:`run_example` is the runner: it runs the runs (a progress bar on a terminal), measures,
judges every claim, writes the figures when given a folder (the CLI has opened it through
:class:`~armcontrol.config.output.OutputFolder` before any work) and returns the
:class:`~armcontrol.examples.result.ExampleResult` that the CLI prints and the tests read.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..sim.result import Result
from .result import SOURCES, ExampleResult, Statement

#: ``predicate(m) -> (holds, measured text)``; ``holds`` may be a numpy bool (a comparison of
#: measured numbers), the runner reads it with ``bool()``.
Predicate = Callable[[SimpleNamespace], tuple[bool | np.bool_, str]]


@dataclass(frozen=True)
class Run:
    """One simulation of an example: ``simulate(quick) -> Result`` under a stable ``key``.

    ``label`` is what people read (the metrics table, figure legends; default: the key).
    """

    key: str
    simulate: Callable[[bool], Result]
    label: str = ""

    def __post_init__(self):
        _check_key("Run.key", self.key)
        if not self.label:
            object.__setattr__(self, "label", self.key)


@dataclass(frozen=True)
class Claim:
    """One statement of an example: ``text`` (what is claimed), ``source`` ("book": the text
    states it, "derived": it follows from the text's law and numbers, "own": the
    implementation's own number, the text gives none) and ``predicate(m) -> (holds, measured)``.

    ``text`` may be a function of ``quick`` where the claim's expected value depends on the run
    length (a shorter quick run reaches a smaller peak), never of a measurement.
    """

    key: str
    text: str | Callable[[bool], str]
    source: str
    predicate: Predicate

    def __post_init__(self):
        _check_key("Claim.key", self.key)
        if self.source not in SOURCES:
            raise ValueError(f"Claim.source must be one of {SOURCES}, got {self.source!r}")


@dataclass(frozen=True)
class Metric:
    """One row of the metrics table: ``row`` (a run's label or a group), ``quantity`` with its
    unit, ``value(m) -> text``."""

    row: str
    quantity: str
    value: Callable[[SimpleNamespace], str]


@dataclass(frozen=True)
class Example:
    """A worked example (see the module docstring). ``runs``, ``claims`` and ``metrics`` may be
    functions of ``quick`` where the set itself depends on it (a claim about the end of the long
    run only, a row for its final value)."""

    id: str
    title: str
    runs: Sequence[Run] | Callable[[bool], Sequence[Run]]
    claims: Sequence[Claim] | Callable[[bool], Sequence[Claim]]
    measure: Callable[[SimpleNamespace], Mapping[str, Any]] | None = None
    metrics: Sequence[Metric] | Callable[[bool], Sequence[Metric]] = ()
    notes: Sequence[str | Callable[[SimpleNamespace], str]] = ()
    figures: Callable[[SimpleNamespace, Path], list[Path]] | None = None
    progress: bool = field(default=True, compare=False)
    batch: Callable[[Sequence[Run], bool], Mapping[str, Result]] | None = None

    def __post_init__(self):
        if not callable(self.claims):
            _claims_of(self, False)


def _claims_of(example: Example, quick: bool) -> list[Claim]:
    claims = list(example.claims(quick) if callable(example.claims) else example.claims)
    keys = [c.key for c in claims]
    doubled = sorted({k for k in keys if keys.count(k) > 1})
    if doubled:
        raise ValueError(f"example {example.id}: claim keys used twice: {doubled}")
    return claims


def _check_key(what: str, key: str) -> None:
    if not key or not key.replace("_", "").isalnum() or not key.isascii() or key != key.lower():
        raise ValueError(
            f"{what} must be a lower-case ASCII identifier (letters, digits, _), got {key!r}"
        )


def _runs_of(example: Example, quick: bool) -> list[Run]:
    runs = list(example.runs(quick) if callable(example.runs) else example.runs)
    keys = [r.key for r in runs]
    doubled = sorted({k for k in keys if keys.count(k) > 1})
    if doubled:
        raise ValueError(f"example {example.id}: run keys used twice: {doubled}")
    return runs


def run_example(example: Example, out_dir=None, quick: bool = False) -> ExampleResult:
    """Run ``example``'s runs, measure, judge its claims and (with ``out_dir``) draw its figures."""
    runs = _runs_of(example, quick)
    results: dict[str, Result] = {}
    if runs and example.batch is not None:
        results = dict(example.batch(runs, quick))
        if set(results) != {r.key for r in runs}:
            raise ValueError(f"example {example.id}: batch() returned {sorted(results)}, "
                             f"not the runs {[r.key for r in runs]}")  # fmt: skip
    elif runs:
        from tqdm.auto import tqdm

        # progress on a terminal only (disable=None: off when stderr is not a TTY)
        bar = tqdm(runs, desc=example.id, unit="run", disable=None if example.progress else True,
                   leave=False)  # fmt: skip
        for run in bar:
            results[run.key] = run.simulate(quick)
    m = SimpleNamespace(quick=quick, runs=results, labels={r.key: r.label for r in runs})
    if example.measure is not None:
        measured = dict(example.measure(m))
        clash = sorted(set(measured) & set(vars(m)))
        if clash:
            raise ValueError(f"example {example.id}: measure() returns reserved names {clash}")
        vars(m).update(measured)
    statements = []
    for claim in _claims_of(example, quick):
        holds, evidence = claim.predicate(m)
        text = claim.text(quick) if callable(claim.text) else claim.text
        statements.append(Statement(text, claim.source, bool(holds), evidence, claim.key))
    rows = example.metrics(quick) if callable(example.metrics) else example.metrics
    outcome = ExampleResult(
        example=example.id,
        title=example.title,
        results=results,
        metrics=[(r.row, r.quantity, r.value(m)) for r in rows],
        statements=statements,
        notes=[n(m) if callable(n) else n for n in example.notes],
        labels=dict(m.labels),
    )
    if out_dir is not None and example.figures is not None:
        outcome.files = list(example.figures(m, Path(out_dir)))
    return outcome


def run_figures(m: SimpleNamespace, folder: Path, robot, nested: bool = True) -> list[Path]:
    """Every figure of :func:`armcontrol.sim.figures.save_all` for each run, into
    ``folder/<slug of the run's label>/`` (:func:`~.run_figures.slug`; ``nested=False``: an
    example of one run, into ``folder``)."""
    from ..sim.figures import save_all
    from .run_figures import slug

    if not nested:
        (result,) = m.runs.values()
        return save_all(result, folder, robot)
    files: list[Path] = []
    for key, result in m.runs.items():
        files += save_all(result, folder / slug(m.labels[key]), robot)
    return files


__all__ = ["Claim", "Example", "Metric", "Run", "run_example", "run_figures"]
