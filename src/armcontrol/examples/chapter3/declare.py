"""Chapter 3's closed-form examples as declarations (:class:`~..declaration.Example`).

A chapter-3 example computes model quantities, it simulates nothing: it has no runs, and its
``measure`` derives every closed form. Each form is declared in two halves:

* :class:`Printed` (static, at import): the stable key, the label, what the book prints, the
  misprint reason if the example finds one, the report's section and note. It gives the claim
  (text and source) of the form: "label: book prints X; agrees with the derivation" (book),
  "label: book prints X; misprint — why" (derived) or "label: not printed, derived here"
  (derived);
* :class:`Derived` (computed by the example's ``derive``): this library's form, its independent
  checks, armcontrol.model's numeric value. The verdict's measured line shows the comparison,
  the derived form and the checks.

:func:`closed_form_example` joins the halves into the Example: one claim per form (keyed by
:attr:`Printed.key`) and the example's further claims, a numbers table row per numeric form,
and ``example.md`` (:func:`.forms.report`) as its figure.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from ..declaration import Claim, Example, Metric
from ..result import Statement
from .forms import MISPRINT, Check, Compared, Form, Names, compare, numbers_row, report, short, tidy


@dataclass(frozen=True)
class Printed:
    """The static half of a closed form (see the module docstring).

    ``printed`` None: the book does not print it; ``misprint``: why the printed form is wrong
    ("" when it is expected to agree); ``table``: the form is numeric at the stated
    configuration, so it has a row in the numbers table.
    """

    key: str
    label: str
    printed: object = None
    misprint: str = ""
    section: str = ""
    note: str = ""
    table: bool = True

    @property
    def kind(self) -> str:
        """ "agrees", "misprint" or "derived" (not printed)."""
        if self.printed is None:
            return "derived"
        return "misprint" if self.misprint else "agrees"


@dataclass(frozen=True)
class Derived:
    """The computed half of a closed form: this library's ``form``, its independent
    ``checks``, armcontrol.model's ``numeric`` value at the stated configuration, an
    ``agreement`` the example decides itself (numbers printed to two figures) and a ``note``
    for the report that depends on the derivation (replaces :attr:`Printed.note`)."""

    form: object
    checks: tuple[Check, ...] = ()
    numeric: object = None
    agreement: tuple[bool, str] | None = None
    note: str | None = None


def join(spec: Printed, d: Derived) -> Form:
    """The :class:`~.forms.Form` of the two halves."""
    return Form(spec.label, d.form, spec.printed, spec.misprint, tuple(d.checks), d.agreement,
                d.numeric, spec.section, spec.note if d.note is None else d.note)  # fmt: skip


def claim_text(spec: Printed, names: Names) -> str:
    """The claim of a form (see the module docstring)."""
    if spec.kind == "derived":
        return f"{spec.label}: not printed, derived here"
    printed = f"{spec.label}: book prints {short(spec.printed, names)}"
    if spec.kind == "agrees":
        return f"{printed}; agrees with the derivation"
    return f"{printed}; {MISPRINT} {spec.misprint}"


def evidence(c: Compared, names: Names) -> str:
    """The measured line of a form: the comparison, the derived form (when the book's differs
    or is not printed) and every check."""
    parts = [] if c.kind == "derived" else [c.evidence]
    if c.kind != "agrees":
        parts.append(f"derived {short(tidy(c.form.derived), names)}")
    parts += [f"{'ok' if k.passed else 'FAILED'}: {k.text} ({k.measured})" for k in c.checks]
    return "; ".join(parts)


def _form_claim(spec: Printed, names: Names) -> Claim:
    def predicate(m):
        c = m.compared[spec.key]
        return c.reproduced, evidence(c, names)

    return Claim(spec.key, claim_text(spec, names), "derived" if spec.kind != "agrees" else "book",
                 predicate)  # fmt: skip


def _row(spec: Printed) -> Metric:
    def value(m):
        row = numbers_row(m.compared[spec.key], m.values)
        if row is None:
            raise ValueError(f"{spec.label}: declared numeric (table=True) but not numeric")
        _, printed, derived, numeric = row
        return f"book {printed} | derived {derived} | numeric {numeric}"

    return Metric("stated configuration", spec.label, value)


#: Notes every closed-form example of the chapter prints.
NOTE_NO_NUMBERS = (
    "the book prints no numbers; the numbers table is at this implementation's stated "
    "configuration, with armcontrol.model's numeric dynamics beside the closed forms"
)
NOTE_REPORT = "report with the LaTeX of every printed and derived form: example.md (with --out)"


def closed_form_example(
    id: str,
    title: str,
    specs: Sequence[Printed],
    derive: Callable[[], Mapping[str, Any]],
    values: Callable[[], Mapping],
    *,
    names: Names,
    intro: Sequence[str],
    configuration: str,
    claims: Sequence[Claim] = (),
    notes: Sequence[str] = (),
) -> Example:
    """The Example of a chapter-3 module.

    ``derive()`` returns {"forms": {key: Derived}, ...}: a :class:`Derived` for every key of
    ``specs`` and whatever further quantities ``claims`` (the example's statements that are not
    closed forms) read from ``m``. It is computed once (cached: it depends on nothing but the
    module's constants; ``quick`` changes nothing). ``values()`` maps every symbol to its
    number at the stated configuration.
    """
    keys = [s.key for s in specs]
    once = cache(derive)

    def measure(m: SimpleNamespace) -> dict:
        d = dict(once())
        derived = d.pop("forms")
        if set(derived) != set(keys):
            raise ValueError(f"example {id}: derived forms {sorted(derived)} ≠ declared {keys}")
        vals = values()
        compared = {s.key: compare(join(s, derived[s.key]), vals, names) for s in specs}
        return {"compared": compared, "values": vals, **d}

    def figures(m: SimpleNamespace, folder: Path) -> list[Path]:
        further = []
        for c in claims:
            holds, measured = c.predicate(m)
            text = c.text(m.quick) if callable(c.text) else c.text
            further.append(Statement(text, c.source, bool(holds), measured, c.key))
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "example.md"
        compared = [m.compared[k] for k in keys]
        text = report(id, title, intro, configuration, compared, m.values, names, further)
        path.write_text(text, encoding="utf-8")
        return [path]

    return Example(
        id=id,
        title=title,
        runs=(),  # no simulation: every quantity is derived in ``measure``
        measure=measure,
        claims=[_form_claim(s, names) for s in specs] + list(claims),
        metrics=[_row(s) for s in specs if s.table],
        notes=tuple(notes),
        figures=figures,
    )
