"""Field kinds of the configuration schema and the table checker that applies them.

Each field checks one TOML value and returns it normalized (still TOML-native: numbers, strings,
lists), or :data:`INVALID` after recording an :class:`~armcontrol.config.issues.Issue` that
names the path, the value and what is allowed. :func:`check_table` applies a spec to a table,
refuses unknown keys, fills defaults and keeps going after a bad field, so every problem of a
file is reported at once.
"""

from __future__ import annotations

import copy
import difflib
import enum
from collections.abc import Callable, Sequence

from ..ranges import entries_problem, number_problem
from ..ranges import is_number as _is_number
from ..ranges import range_text as _bounds_text
from ..ranges import within as _within
from .issues import MISSING, Issues


class _Invalid(enum.Enum):
    """The one value of a refused entry (an enum member, so type checkers narrow on ``is``)."""

    INVALID = "INVALID"

    def __repr__(self) -> str:
        return "INVALID"

    __str__ = __repr__


INVALID = _Invalid.INVALID


class Field:
    """A key of a table: its ``default`` (:data:`MISSING` = required, None = optional, no
    default) and ``doc`` (what it means, shown when it is missing)."""

    def __init__(self, default=None, doc: str = ""):
        self.default = default
        self.doc = doc

    @property
    def required(self) -> bool:
        return self.default is MISSING

    def check(self, value, path: str, issues: Issues):
        raise NotImplementedError


class Real(Field):
    """A finite real number within optional bounds (an integer is accepted)."""

    def __init__(self, default=None, doc="", *, gt=None, ge=None, lt=None, le=None):
        super().__init__(default, doc)
        self.bounds = (gt, ge, lt, le)

    def check(self, value, path, issues):
        gt, ge, lt, le = self.bounds
        why = number_problem(value, gt=gt, ge=ge, lt=lt, le=le)  # the API's words too
        if why:
            issues.add(path, value, why)
            return INVALID
        return float(value)


class Integer(Field):
    """A whole number (written without a decimal point) within optional bounds."""

    def __init__(self, default=None, doc="", *, ge=None, le=None):
        super().__init__(default, doc)
        self.bounds = (None, ge, None, le)

    def check(self, value, path, issues):
        rule = _bounds_text(*self.bounds)
        if not isinstance(value, int) or isinstance(value, bool):
            issues.add(path, value, "must be an integer" + (f" {rule}" if rule else ""))
            return INVALID
        if not _within(value, *self.bounds):
            issues.add(path, value, f"must be an integer {rule}")
            return INVALID
        return value


class Flag(Field):
    """true or false."""

    def check(self, value, path, issues):
        if not isinstance(value, bool):
            issues.add(path, value, "must be true or false")
            return INVALID
        return value


class Text(Field):
    """A string, optionally with one of the given ``suffixes``."""

    def __init__(self, default=None, doc="", *, suffixes: Sequence[str] = ()):
        super().__init__(default, doc)
        self.suffixes = tuple(suffixes)

    def check(self, value, path, issues):
        if not isinstance(value, str) or not value:
            issues.add(path, value, "must be a non-empty string")
            return INVALID
        if self.suffixes and not value.lower().endswith(self.suffixes):
            issues.add(path, value, f"must end with one of: {', '.join(self.suffixes)}")
            return INVALID
        return value


class Choice(Field):
    """One of a list of names; ``options`` may be a callable (a registry read at check time)."""

    def __init__(self, options: Sequence[str] | Callable[[], Sequence[str]], default=None, doc=""):
        super().__init__(default, doc)
        self._options = options

    @property
    def options(self) -> tuple[str, ...]:
        opts = self._options() if callable(self._options) else self._options
        return tuple(opts)

    def check(self, value, path, issues):
        options = self.options
        if not isinstance(value, str) or value not in options:
            hint = ""
            if isinstance(value, str):
                close = difflib.get_close_matches(value, options, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
            issues.add(path, value, f"must be one of: {', '.join(options)}{hint}")
            return INVALID
        return value


class Numbers(Field):
    """A number, a list of numbers or a list of equal-length lists (``ranks`` says which are
    allowed), every entry finite and within optional bounds. Lengths that depend on the arm
    (n joints) are checked when the job is built."""

    def __init__(self, default=None, doc="", *, ranks=(0, 1), gt=None, ge=None, length=None):
        super().__init__(default, doc)
        self.ranks = tuple(ranks)
        self.bounds = (gt, ge, None, None)
        self.length = length

    def _shape_text(self) -> str:
        names = {0: "a number", 1: "a list of numbers", 2: "a list of lists of numbers (a matrix)"}
        if self.length is not None:
            names[1] = f"a list of {self.length} numbers"
        return " or ".join(names[r] for r in self.ranks)

    def check(self, value, path, issues):
        rank = _rank(value)
        if rank not in self.ranks:
            issues.add(path, value, f"must be {self._shape_text()}")
            return INVALID
        why = entries_problem(_flatten(value), gt=self.bounds[0], ge=self.bounds[1])
        if why:
            issues.add(path, value, why)
            return INVALID
        if self.length is not None and rank == 1 and len(value) != self.length:
            issues.add(path, value, f"must have {self.length} entries, got {len(value)}")
            return INVALID
        return _as_floats(value)


class Gain(Numbers):
    """A feedback gain: a number (K·I), n numbers (diagonal) or an n×n matrix. Its sign and
    shape are checked with the arm (:meth:`BuildContext.gain`)."""

    def __init__(self, default=None, doc=""):
        super().__init__(default, doc, ranks=(0, 1, 2))


def _rank(value) -> int | None:
    if _is_number(value):
        return 0
    if isinstance(value, list) and value and all(_is_number(v) for v in value):
        return 1
    if (
        isinstance(value, list)
        and value
        and all(isinstance(v, list) and v and all(_is_number(x) for x in v) for v in value)
        and len({len(v) for v in value}) == 1
    ):
        return 2
    return None


def _flatten(value) -> list:
    if isinstance(value, list):
        return [x for v in value for x in _flatten(v)]
    return [value]


def _as_floats(value):
    if isinstance(value, list):
        return [_as_floats(v) for v in value]
    return float(value)


class Names(Field):
    """``true`` (all of ``options``), ``false`` (none) or a list of some of them."""

    def __init__(self, options: Sequence[str], default=True, doc=""):
        super().__init__(default, doc)
        self.options = tuple(options)

    def check(self, value, path, issues):
        allowed = f"must be true, false or a list of: {', '.join(self.options)}"
        if isinstance(value, bool):
            return list(self.options) if value else []
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            issues.add(path, value, allowed)
            return INVALID
        bad = [v for v in value if v not in self.options]
        if bad:
            issues.add(path, value, f"unknown name {bad[0]!r}; {allowed}")
            return INVALID
        return list(dict.fromkeys(value))


class Words(Field):
    """A non-empty list of distinct strings whose allowed values depend on the arm (checked
    when the job is built, e.g. the NN input names ``e1``, ``q_d2``)."""

    def check(self, value, path, issues):
        ok = isinstance(value, list) and value and all(isinstance(v, str) for v in value)
        if not ok:
            issues.add(path, value, "must be a non-empty list of names")
            return INVALID
        if len(set(value)) != len(value):
            issues.add(path, value, "must not name an entry twice")
            return INVALID
        return list(value)


class Table(Field):
    """A nested table with its own spec."""

    def __init__(self, spec: dict[str, Field], default=None, doc=""):
        super().__init__(default, doc)
        self.spec = spec

    def check(self, value, path, issues):
        return check_table(value, self.spec, path, issues)


class AnyTable(Field):
    """A table whose keys are checked elsewhere (e.g. a named arm's constructor options)."""

    def check(self, value, path, issues):
        if not isinstance(value, dict):
            issues.add(path, value, "must be a table")
            return INVALID
        return dict(value)


def unknown_key(path: str, key: str, value, allowed: Sequence[str], issues: Issues, what="key"):
    """Record an unknown key, listing the allowed ones and the closest match."""
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    listing = ", ".join(allowed) if allowed else "none"
    issues.add(f"{path}.{key}" if path else key, value, f"unknown {what}; allowed: {listing}{hint}")


def check_table(
    data, spec: dict[str, Field], path: str, issues: Issues, *, what: str = "key"
) -> dict | _Invalid:
    """Check ``data`` against ``spec``: refuse unknown keys and bad values, fill defaults.

    Returns the normalized table (invalid keys left out; optional keys without a default and
    not given left out) or :data:`INVALID` when ``data`` is not a table at all.
    """
    if not isinstance(data, dict):
        issues.add(path, data, f"must be a table ([{path}] or {path} = {{...}})")
        return INVALID
    out = {}
    for key, value in data.items():
        if key not in spec:
            unknown_key(path, key, value, list(spec), issues, what)
    for key, field in spec.items():
        where = f"{path}.{key}" if path else key
        if key not in data:
            if field.required:
                what = f"required: {field.doc}" if field.doc else "required"
                if isinstance(field, Choice):
                    what += f"; one of: {', '.join(field.options)}"
                issues.add(where, MISSING, what)
            elif field.default is not None:
                out[key] = field.check(copy.deepcopy(field.default), where, issues)
            continue
        checked = field.check(data[key], where, issues)
        if checked is not INVALID:
            out[key] = checked
    return out
