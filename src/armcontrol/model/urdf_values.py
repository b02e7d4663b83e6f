"""The numbers of a URDF checked before it is parsed, so that every refusal names the file, the
element (the link or joint, the tag, the attribute) and the value (issue 12).

urdf_parser_py refuses a bad number with "Invalid vector length" or "could not convert string to
float: 'a'", sometimes without saying where; a NaN joint limit it accepts. Here each numeric
attribute of the URDF spec is read first: vectors must have their length (``xyz``, ``rpy``,
``size``, ``scale``: 3; ``rgba``: 4) and every entry must be a number; geometry and inertial
numbers must be finite, limits may be ±inf but not NaN; ``<joint type>`` must be a URDF type.
:func:`describe_parser_error` rewrites what the parser still refuses (its XPath) the same way.
"""

from __future__ import annotations

import math
import re

from lxml import etree

#: tag → {attribute: (entries, finite)}; ``entries`` None for one number.
_NUMBERS: dict[str, dict[str, tuple[int | None, bool]]] = {
    "origin": {"xyz": (3, True), "rpy": (3, True)},
    "axis": {"xyz": (3, True)},
    "mass": {"value": (None, True)},
    "inertia": {k: (None, True) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    "limit": {k: (None, False) for k in ("lower", "upper", "effort", "velocity")},
    "dynamics": {"damping": (None, True), "friction": (None, True)},
    "mimic": {"multiplier": (None, True), "offset": (None, True)},
    "safety_controller": {
        k: (None, False)
        for k in ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity")
    },
    "calibration": {"rising": (None, True), "falling": (None, True)},
    "box": {"size": (3, True)},
    "cylinder": {"radius": (None, True), "length": (None, True)},
    "sphere": {"radius": (None, True)},
    "mesh": {"scale": (3, True)},
    "color": {"rgba": (4, True)},
}
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _owner(element) -> str:
    """``link 'l1' <inertial>/<origin>``: the link or joint an element belongs to, and its tags
    below that owner."""
    tags = []
    node = element
    while node is not None and node.tag not in ("link", "joint", "robot"):
        tags.append(f"<{node.tag}>")
        node = node.getparent()
    if node is None or node.tag == "robot":
        return "/".join(reversed(tags)) or "<robot>"
    owner = f"{node.tag} {node.get('name')!r}"
    return owner + (" " + "/".join(reversed(tags)) if tags else "")


def _number_problem(text: str, entries, finite: bool) -> str | None:
    parts = text.split()
    want = "a number" if entries is None else f"{entries} numbers"
    if finite:
        want = "a finite number" if entries is None else f"{entries} finite numbers"
    if entries is not None and len(parts) != entries:
        return f"must be {want} separated by spaces, got {len(parts)}"
    if entries is None and len(parts) != 1:
        return f"must be {want}"
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            return f"must be {want}; {p!r} is not a number"
        if math.isnan(v) or (finite and math.isinf(v)):
            return f"must be {want}, got {p}"
    return None


def check_values(data: bytes, where: str) -> None:
    """Refuse the first malformed number or joint type of a URDF document with a
    :class:`~armcontrol.model.urdf.URDFError` naming ``where``, the element and the value.
    XML that does not parse is left to the parser (its message names line and column)."""
    from .urdf import URDFError

    try:
        root = etree.fromstring(data, parser=etree.XMLParser(resolve_entities=False))
    except (etree.XMLSyntaxError, ValueError):
        return
    for element in root.iter():
        if not isinstance(element.tag, str):
            continue  # comments, processing instructions
        if element.tag == "joint" and element.getparent() is root:
            kind = element.get("type")
            if kind not in JOINT_TYPES:
                raise URDFError(
                    f"{where}: joint {element.get('name')!r}: type = {kind!r}: must be one of "
                    f"{', '.join(JOINT_TYPES)}"
                )
        for attribute, (entries, finite) in _NUMBERS.get(element.tag, {}).items():
            text = element.get(attribute)
            if text is None:
                continue
            why = _number_problem(text, entries, finite)
            if why:
                raise URDFError(f"{where}: {_owner(element)}: {attribute} = {text!r}: {why}")


_XPATH = re.compile(r"ParseError in (\S+):\s*(.*)", re.S)
_STEP = re.compile(r"(\w+)(?:\[@name='([^']*)'\])?(?:\[@(\w+)\])?")


def describe_parser_error(message: str) -> str:
    """``ParseError in /robot[@name='r']/joint[@name='j1']/limit[@lower]: could not …`` →
    ``joint 'j1' <limit> lower: could not …`` (one line); other messages unchanged."""
    match = _XPATH.fullmatch(message.strip())
    if match is None:
        return " ".join(message.split())
    path, what = match.groups()
    owner, attribute = "", None
    tags: list[str] = []
    for step in path.strip("/").split("/"):
        m = _STEP.fullmatch(step)
        if m is None:
            return " ".join(message.split())
        tag, name, attr = m.groups()
        if tag in ("link", "joint") and name is not None:
            owner, tags = f"{tag} {name!r}", []
        elif tag != "robot":
            tags.append(f"<{tag}>")
        attribute = attr or attribute
    head = " ".join(p for p in (owner, "/".join(tags)) if p) or "<robot>"
    if attribute:
        head += f" {attribute}"
    return f"{head}: {' '.join(what.split())}"


__all__ = ["JOINT_TYPES", "check_values", "describe_parser_error"]
