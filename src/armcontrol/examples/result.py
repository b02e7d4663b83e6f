"""What a worked example returns: its runs, a metrics table, a verdict on the book's statements."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..sim.result import Result

#: Where a checked statement comes from.
SOURCES = ("book", "derived", "own")


@dataclass(frozen=True)
class Statement:
    """One checked claim of an example.

    ``source`` is "book" (the book states it), "derived" (follows from the book's law and numbers
    by hand, e.g. an analytic error solution) or "own" (the book gives nothing: the number is this
    implementation's, shown so that a regression is visible). ``reproduced`` says whether the
    simulation agrees; ``measured`` is the evidence, as text; ``key`` the claim's stable name
    (examples declared with :mod:`~armcontrol.examples.declaration`; empty in the others).
    """

    text: str
    source: str
    reproduced: bool
    measured: str
    key: str = ""

    def __post_init__(self):
        if self.source not in SOURCES:
            raise ValueError(f"Statement.source must be one of {SOURCES}, got {self.source!r}")


@dataclass
class ExampleResult:
    """The outcome of ``run()`` of one worked example.

    ``results`` maps a run's key (a declared example: e.g. "t_5_ms", its label "T = 5 ms" in
    ``labels``; an example not yet declared: its name) to its
    :class:`~armcontrol.sim.result.Result`; ``metrics`` rows are (run, quantity, value);
    ``statements`` are the checked claims; ``files`` the figures written.
    """

    example: str
    title: str
    results: dict[str, Result]
    metrics: list[tuple[str, str, str]]
    statements: list[Statement]
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    labels: dict[str, str] = field(default_factory=dict)

    @property
    def all_reproduced(self) -> bool:
        return all(s.reproduced for s in self.statements)

    def statement(self, key: str) -> Statement:
        """The statement of key ``key``; in an example not yet declared (its statements have
        no keys), the one whose text starts with ``key`` (KeyError if none)."""
        for s in self.statements:
            if s.key and s.key == key:
                return s
        keyed = [s.key for s in self.statements if s.key]
        if keyed:
            raise KeyError(f"example {self.example}: no statement {key!r}; keys: {keyed}")
        for s in self.statements:
            if s.text.startswith(key):
                return s
        raise KeyError(f"example {self.example}: no statement starting with {key!r}")

    def table(self) -> str:
        """The metrics as an aligned text table."""
        rows = [("run", "quantity", "value"), *self.metrics]
        w0 = max(len(r[0]) for r in rows)
        w1 = max(len(r[1]) for r in rows)
        return "\n".join(f"{a:<{w0}}  {b:<{w1}}  {c}" for a, b, c in rows)

    @property
    def source_text(self) -> str:
        """What the statements come from: "the paper" (Yu et al. 2020: the ``ts-`` examples)
        or "the book"."""
        return "the paper" if self.example.startswith("ts") else "the book"

    @property
    def verdict(self) -> str:
        """Which statements of the book (or the paper) were reproduced, and which numbers are
        the implementation's own (checked against themselves: "OWN CHECK", not "REPRODUCED")."""
        lines = [f"Example {self.example}: {self.title}", ""]
        src = self.source_text
        groups = (
            ("book", f"Statements of {src}"),
            ("derived", f"Derived from {src}'s law and numbers (not printed)"),
            ("own", f"The implementation's own numbers ({src} gives none)"),
        )
        for source, heading in groups:
            chosen = [s for s in self.statements if s.source == source]
            if not chosen:
                continue
            lines.append(f"{heading}:")
            for s in chosen:
                if source == "own":
                    mark = "OWN CHECK OK" if s.reproduced else "OWN CHECK NOT REPRODUCED"
                else:
                    mark = "REPRODUCED" if s.reproduced else "NOT REPRODUCED"
                lines.append(f"  [{mark}] {s.text}")
                lines.append(f"      measured: {s.measured}")
            lines.append("")
        for note in self.notes:
            lines.append(f"note: {note}")
        book = [s for s in self.statements if s.source == "book"]
        ok = sum(s.reproduced for s in book)
        lines.append(f"{ok} of {len(book)} statements of {src} reproduced.")
        others = [s for s in self.statements if s.source != "book"]
        if others:
            lines.append(
                f"{sum(s.reproduced for s in others)} of {len(others)} derived/own checks passed."
            )
        return "\n".join(lines)
