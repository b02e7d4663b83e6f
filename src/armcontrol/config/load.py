"""Reading a TOML job file (or the built-in demo) and writing a checked configuration back."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from .issues import ConfigError, Issue
from .job import Job, build_job


def read_toml(path) -> dict:
    """The parsed document; a file that cannot be read or parsed is a :class:`ConfigError`."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError([Issue("(file)", str(path), f"cannot be read: {exc}")]) from None
    return parse_toml(text, str(path))


def parse_toml(text: str, source: str | None = None) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(
            [Issue("(file)", source or "<text>", f"is not valid TOML: {exc}")], source
        ) from None


def load_config(path) -> Job:
    """Read, check and build the job of a TOML file. A relative ``robot.urdf`` is read from the
    file's folder; ``outputs.folder`` is relative to the working directory."""
    path = Path(path)
    return build_job(read_toml(path), source=str(path), base_dir=path.parent)


def loads_config(text: str, *, source: str | None = None, base_dir=None) -> Job:
    """Check and build the job of TOML text."""
    return build_job(parse_toml(text, source), source=source, base_dir=base_dir)


def demo_text() -> str:
    """The built-in default job, ``armcontrol/data/demo.toml``."""
    return resources.files("armcontrol.data").joinpath("demo.toml").read_text(encoding="utf-8")


def load_demo() -> Job:
    """The built-in default job (PUMA 560, computed torque, the benchmark reference)."""
    return loads_config(demo_text(), source="demo.toml")


def dumps(config: dict) -> str:
    """A checked configuration (``Job.config``) as TOML text; reading it back gives the same
    configuration (the defaults it filled in are written out)."""
    import tomli_w

    return tomli_w.dumps(config)
