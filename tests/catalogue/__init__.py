"""Every built-in controller, each with a small job it can run (for the loop-equality test).

One module per family: ``core`` (this session's first laws), ``chapter4``, ``chapter5``,
``chapter6``. Each exposes ``EXAMPLES``, a list of :class:`~catalogue.example.Example`;
``NOT_COMPILED`` maps a controller class that truly cannot be compiled to the reason.
``tests/sim/test_every_law_in_both_loops.py`` walks every Controller subclass in
``armcontrol.control`` and requires each to have an example (or a reason), then runs each
example through the compiled and the Python loop.
"""

from __future__ import annotations

import importlib

FAMILIES = (
    "core",
    "chapter4",
    "chapter5",
    "chapter6",
    "chapter7",
    "chapter7_actuators",
    "chapter8",
    "chapter9",
)


def all_examples():
    """(examples, not_compiled) of every family module present."""
    examples, not_compiled = [], {}
    for name in FAMILIES:
        try:
            module = importlib.import_module(f"catalogue.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"catalogue.{name}":
                raise
            continue
        examples.extend(module.EXAMPLES)
        not_compiled.update(getattr(module, "NOT_COMPILED", {}))
    return examples, not_compiled
