"""Servo rows on the wire: the control socket's encoding of a block of log rows, and its decoding.

A block is the rows [first, next) of one arm's log ring (:class:`~armcontrol.platform.loop.
LogRing`), optionally only some of its fields (``fields=q,torque``: the columns of those fields,
``t`` always first) and every ``stride``-th row (rows whose index is a multiple of ``stride``).
Two encodings:

- ``json``: ``"rows"``, a list of rows (lists of numbers in the order of ``fields``, NaN as
  ``null``), readable by anything;
- ``b64``: ``"data"``, the rows as little-endian float64 bytes (``"shape"`` [m, w], row-major),
  base64 — NaN kept, about 20 times cheaper to make than the JSON (no float is printed).

Cost: everything here runs in the platform's process, beside the servo loop, under the same
interpreter lock. Each C call that encodes (``tolist``, ``json.dumps``, ``b64encode``) holds the
lock for its whole duration, so big blocks are encoded in pieces (:data:`JSON_PIECE` numbers,
:data:`B64_PIECE` bytes: tens of µs each), between which the servo thread gets the lock back
at the interpreter's switch interval.
"""

from __future__ import annotations

import base64
import json

import numpy as np

#: Numbers per ``tolist`` + ``json.dumps`` call (≈ 40 µs a piece).
JSON_PIECE = 256
#: Bytes per ``b64encode`` call (a multiple of 3, so the pieces join into one base64 text).
B64_PIECE = 3 * (1 << 14)
ENCODINGS = ("json", "b64")


def select(ring_fields, names: list[str] | None) -> tuple[np.ndarray | None, list[list]]:
    """(column indices, fields of the selection as [name, first column, width]) of the
    ``names`` among ``ring_fields`` [(name, offset, width)], ``t`` first; None for all.

    Raises
    ------
    ValueError
        An unknown name, naming it and the fields there are.
    """
    if not names:
        return None, [[f, int(o), int(w)] for f, o, w in ring_fields]
    known = {f: (int(o), int(w)) for f, o, w in ring_fields}
    wanted = ["t"] + [n for n in dict.fromkeys(names) if n != "t"]
    bad = [n for n in wanted if n not in known]
    if bad:
        raise ValueError(f"fields: no signal {bad[0]!r}; the signals: {', '.join(known)}")
    cols: list[int] = []
    out: list[list] = []
    k = 0
    for name in wanted:
        o, w = known[name]
        cols.extend(range(o, o + w))
        out.append([name, k, w])
        k += w
    return np.array(cols, dtype=np.intp), out


def take(rows: np.ndarray, first: int, cols: np.ndarray | None, stride: int) -> np.ndarray:
    """The rows of a block whose index is a multiple of ``stride``, the columns ``cols``."""
    if stride > 1:
        start = (-first) % stride
        rows = rows[start::stride]
    if cols is not None:
        rows = rows[:, cols]
    return np.ascontiguousarray(rows, dtype=float)


def encode(block: np.ndarray, encoding: str) -> dict:
    """The block's payload entries: ``{"rows": [...]}`` or ``{"data", "shape", "dtype"}``."""
    if encoding == "b64":
        raw = block.astype("<f8", copy=False).tobytes()
        text = "".join(
            base64.b64encode(raw[i : i + B64_PIECE]).decode("ascii")
            for i in range(0, len(raw), B64_PIECE)
        )
        return {"data": text, "shape": list(block.shape), "dtype": "<f8"}
    return {"rows": RawJSON(json_rows(block))}


def json_rows(block: np.ndarray) -> str:
    """The JSON text of a list of rows (NaN and ±inf as null), made in pieces."""
    if block.size == 0:
        return "[]"
    per = max(1, JSON_PIECE // max(block.shape[1], 1))
    bad = not np.isfinite(block).all()
    parts = []
    for i in range(0, block.shape[0], per):
        piece = block[i : i + per]
        if bad and not np.isfinite(piece).all():
            # an object array: null in JSON (numpy's stubs do not allow the None)
            piece = np.where(np.isfinite(piece), piece, None)  # type: ignore[call-overload]
        parts.append(json.dumps(piece.tolist(), separators=(",", ":"))[1:-1])
    return "[" + ",".join(parts) + "]"


class RawJSON(str):
    """JSON text to be spliced as it is into a payload (:func:`dumps`)."""


def dumps(payload: dict) -> bytes:
    """``json.dumps(payload)`` with :class:`RawJSON` values spliced in unparsed (the rows are
    encoded once, by :func:`json_rows`, not turned back into Python lists)."""
    raw = {k: v for k, v in payload.items() if isinstance(v, RawJSON)}
    if not raw:
        return json.dumps(payload, separators=(",", ":")).encode()
    rest = {k: v for k, v in payload.items() if k not in raw}
    head = json.dumps(rest, separators=(",", ":"))
    tail = ",".join(f"{json.dumps(k)}:{v}" for k, v in raw.items())
    return (head[:-1] + ("," if rest else "") + tail + "}").encode()


def decode(payload: dict) -> np.ndarray:
    """The rows of a block payload (either encoding) as a float array (m, w); null → NaN."""
    if "data" in payload:
        raw = base64.b64decode(payload["data"])
        shape = tuple(payload.get("shape") or (0, 0))
        return np.frombuffer(raw, dtype=payload.get("dtype", "<f8")).reshape(shape).astype(float)
    rows = payload.get("rows") or []
    if not rows:
        return np.zeros((0, sum(int(f[2]) for f in payload.get("fields") or [])))
    return np.array(rows, dtype=float)


def columns(payload: dict, block: np.ndarray) -> dict[str, np.ndarray]:
    """name → the block's columns of that field (m, width) (``t`` etc. as (m, 1))."""
    return {name: block[:, int(o) : int(o) + int(w)] for name, o, w in payload["fields"]}


__all__ = ["ENCODINGS", "RawJSON", "columns", "decode", "dumps", "encode", "select", "take"]
