"""The book's worked examples, each runnable as ``armcontrol example ID``.

:data:`EXAMPLES` maps an example ID ("4.4-1") to the module that implements it. Every module
holds ``EXAMPLE``, a declaration (:class:`~.declaration.Example`: its runs, measurements,
claims, metrics and figures) read by the one runner :func:`~.declaration.run_example`, and a
docstring with the book's set-up, what the translation lost and the defaults chosen. Modules are
imported on demand.
"""

from __future__ import annotations

import importlib
from types import MappingProxyType, ModuleType

from .result import ExampleResult, Statement

EXAMPLES = MappingProxyType(
    {
        "3.2-1": "armcontrol.examples.chapter3.ex_3_2_1",
        "3.2-2": "armcontrol.examples.chapter3.ex_3_2_2",
        "3.2-3": "armcontrol.examples.chapter3.ex_3_2_3",
        "3.3-1": "armcontrol.examples.chapter3.ex_3_3_1",
        "3.5-1": "armcontrol.examples.chapter3.ex_3_5_1",
        "3.6-1": "armcontrol.examples.chapter3.ex_3_6_1",
        "4.2-1": "armcontrol.examples.ex_4_2_1",
        "4.4-1": "armcontrol.examples.ex_4_4_1",
        "4.4-2": "armcontrol.examples.ex_4_4_2",
        "4.4-3": "armcontrol.examples.ex_4_4_3",
        "4.4-4": "armcontrol.examples.ex_4_4_4",
        "4.5-1": "armcontrol.examples.ex_4_5_1",
        "5.2-1": "armcontrol.examples.ex_5_2_1",
        "5.2-2": "armcontrol.examples.ex_5_2_2",
        "5.2-3": "armcontrol.examples.ex_5_2_3",
        "5.2-4": "armcontrol.examples.ex_5_2_4",
        "5.2-5": "armcontrol.examples.ex_5_2_5",
        "5.3-1": "armcontrol.examples.ex_5_3_1",
        "5.3-2": "armcontrol.examples.ex_5_3_2",
        "5.3-3": "armcontrol.examples.ex_5_3_3",
        "5.3-4": "armcontrol.examples.ex_5_3_4",
        "5.3-5": "armcontrol.examples.ex_5_3_5",
        "5.3-6": "armcontrol.examples.ex_5_3_6",
        "5.4-1": "armcontrol.examples.ex_5_4_1",
        "6.2-1": "armcontrol.examples.ex_6_2_1",
        "6.2-2": "armcontrol.examples.ex_6_2_2",
        "6.3-1": "armcontrol.examples.ex_6_3_1",
        "6.4-1": "armcontrol.examples.ex_6_4_1",
        "6.5-1": "armcontrol.examples.ex_6_5_1",
        "6.5-2": "armcontrol.examples.ex_6_5_2",
        "6.6-1": "armcontrol.examples.ex_6_6_1",
        "6.6-2": "armcontrol.examples.ex_6_6_2",
        "6.6-3": "armcontrol.examples.ex_6_6_3",
        "6.7-1": "armcontrol.examples.ex_6_7_1",
        "6.7-2": "armcontrol.examples.ex_6_7_2",
        "ch5-6-mismatch": "armcontrol.examples.mismatch_comparison",
        "ts-4.1": "armcontrol.examples.triple_step.lemniscate",
        "ts-4.2": "armcontrol.examples.triple_step.helix",
        "ts-4.3": "armcontrol.examples.triple_step.circle",
        "ts-variants": "armcontrol.examples.triple_step.variants",
        "7.4-1": "armcontrol.examples.ex_7_4_1",
        "7.4-2": "armcontrol.examples.ex_7_4_2",
        "8-nn": "armcontrol.examples.ex_8_nn",
        "7.2-1": "armcontrol.examples.ex_7_2_1",
        "7.2-2": "armcontrol.examples.ex_7_2_2",
        "7.3-1": "armcontrol.examples.ex_7_3_1",
        "9.2-1": "armcontrol.examples.ex_9_2_1",
        "9.2-2": "armcontrol.examples.ex_9_2_2",
        "9.2-3": "armcontrol.examples.ex_9_2_3",
        "9.5-1": "armcontrol.examples.ex_9_5_1",
        "9-hybrid": "armcontrol.examples.ex_9_hybrid",
        "10.5-1": "armcontrol.examples.ex_10_5_1",
        "10.5-2": "armcontrol.examples.ex_10_5_2",
    }
)


def get(example: str) -> ModuleType:
    """The module of ``example`` (an ID of :data:`EXAMPLES`)."""
    if example not in EXAMPLES:
        raise KeyError(f"unknown example {example!r}; known examples: {', '.join(EXAMPLES)}")
    return importlib.import_module(EXAMPLES[example])


def run(example: str, out_dir=None, quick: bool = False) -> ExampleResult:
    """Run ``example`` (see :func:`get`): its declaration through the runner."""
    from .declaration import run_example

    return run_example(get(example).EXAMPLE, out_dir=out_dir, quick=quick)


__all__ = ["EXAMPLES", "ExampleResult", "Statement", "get", "run"]
