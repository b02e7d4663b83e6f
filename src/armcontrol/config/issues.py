"""What is wrong with a configuration: one :class:`Issue` per field, all reported at once."""

from __future__ import annotations

from dataclasses import dataclass


class _Missing:
    """The value of a required key that the file does not give."""

    def __repr__(self) -> str:
        return "(missing)"


MISSING = _Missing()


def show(value) -> str:
    """A value as the TOML file spells it (strings quoted, booleans lower case), shortened."""
    if value is MISSING:
        return "(missing)"
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = '"' + value.replace('"', '\\"') + '"'
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {show(v)}" for k, v in value.items()) + "}"
    elif isinstance(value, list | tuple):
        text = "[" + ", ".join(show(v) for v in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


@dataclass(frozen=True)
class Issue:
    """One refused field: its dotted ``path`` (``controller.kp``), the ``value`` given and what
    is ``allowed`` (``must be > 0``, ``one of: pd, computed_torque``)."""

    path: str
    value: object
    allowed: str

    def __str__(self) -> str:
        if self.value is MISSING:
            return f"{self.path}: missing; {self.allowed}"
        return f"{self.path} = {show(self.value)}: {self.allowed}"


class ConfigError(ValueError):
    """A configuration that cannot run; ``issues`` lists every refused field."""

    def __init__(self, issues: list[Issue], source: str | None = None):
        self.issues = list(issues)
        self.source = source
        where = f"{source}: " if source else ""
        count = len(self.issues)
        lines = "\n".join(f"  {issue}" for issue in self.issues)
        super().__init__(
            f"{where}{count} problem{'s' if count != 1 else ''} in the configuration:\n{lines}"
        )

    def paths(self) -> list[str]:
        return [issue.path for issue in self.issues]


class Issues(list):
    """The issues found so far, with a helper to add one."""

    def add(self, path: str, value, allowed: str) -> None:
        self.append(Issue(path, value, allowed))
