"""A structural check of MAT v5 files before ``scipy.io.loadmat`` sees them.

scipy's compiled v5 reader trusts the tags of a file: an unknown data-type
code, a complex flag without an imaginary part or a size running past its
parent makes it read out of bounds and crash the interpreter (segmentation
fault, bus error) instead of raising.  :func:`mat5_problem` walks every
element of the file the way the reader will (into compressed elements,
matrices, cells, structures and objects) and reports the first
inconsistency, so a damaged file becomes a clean ``LogError``.

Checked, per matrix (MAT-file format, "miMATRIX format"): the array-flags
element (miUINT32, 8 bytes, a known class), the dimensions (miINT32 or
miUINT32, at least two, none negative), the name (miINT8 / miUINT8 / miUTF8), and then by class: numeric
classes one real (and, when the complex flag is set, one imaginary) element
of a numeric type holding exactly prod(dims) values; char one element; sparse
ir, jc, pr (and pi); cells prod(dims) matrices; structures and objects the
field-name length, the names and nfields * prod(dims) matrices.  Values
themselves are left to scipy.
"""

from __future__ import annotations

import math
import struct
import zlib

__all__ = ["mat5_problem"]

# data types (MAT-file format, table 1-1) and their sizes; 8, 10, 11 are reserved
_NUMERIC = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8}
_INT8, _INT32, _UINT32, _MATRIX, _COMPRESSED = 1, 5, 6, 14, 15
_TEXT = set(_NUMERIC) | {16, 17, 18}  # + miUTF8, miUTF16, miUTF32
_TYPES = _TEXT | {_MATRIX, _COMPRESSED}
_CELL, _STRUCT, _OBJECT, _CHAR, _SPARSE, _FUNCTION, _OPAQUE = 1, 2, 3, 4, 5, 16, 17
_MAX_DEPTH = 32

Element = tuple[int, int, int, int]  # (data type, data start, byte count, tag position)


class _Bad(Exception):
    pass


def _elements(buf: bytes, pos: int, end: int, order: str, top: bool) -> list[Element]:
    """The tagged elements between ``pos`` and ``end`` (framing checked)."""
    out: list[Element] = []
    while pos < end:
        if end - pos < 8:
            raise _Bad(f"element cut short at byte {pos}")
        first, second = struct.unpack_from(order + "II", buf, pos)
        if first >> 16:  # small data element: 2-byte size, 2-byte type, <= 4 bytes of data
            mdtype, nbytes = first & 0xFFFF, first >> 16
            if nbytes > 4 or mdtype not in _TEXT:
                raise _Bad(f"invalid small element at byte {pos}")
            out.append((mdtype, pos + 4, nbytes, pos))
            pos += 8
            continue
        mdtype, nbytes = first, second
        if mdtype not in _TYPES or (mdtype == _COMPRESSED and not top):
            raise _Bad(f"unknown or misplaced data type {mdtype} at byte {pos}")
        if pos + 8 + nbytes > end:
            raise _Bad(f"element at byte {pos} runs past its end")
        out.append((mdtype, pos + 8, nbytes, pos))
        pos += 8 + nbytes + (0 if mdtype == _COMPRESSED else -nbytes % 8)
    return out


def _int32s(buf: bytes, el: Element, order: str) -> tuple[int, ...]:
    return struct.unpack_from(f"{order}{el[2] // 4}i", buf, el[1])


def _expect(el: Element, mdtype: int | set[int], what: str) -> None:
    allowed = mdtype if isinstance(mdtype, set) else {mdtype}
    if el[0] not in allowed:
        raise _Bad(f"{what} of the matrix at byte {el[3]} has data type {el[0]}")


def _children(buf: bytes, els: list[Element], count: int, order: str, depth: int, at: int) -> None:
    if len(els) != count:
        raise _Bad(f"matrix at byte {at} holds {len(els)} elements, expected {count}")
    for el in els:
        _expect(el, _MATRIX, "an element")
        _matrix(buf, el[1], el[1] + el[2], order, depth + 1)


def _fields(buf: bytes, els: list[Element], n: int, order: str, depth: int, at: int) -> None:
    if len(els) < 2:
        raise _Bad(f"structure at byte {at} has no field names")
    _expect(els[0], _INT32, "the field-name length")
    if els[0][2] != 4:
        raise _Bad(f"structure at byte {at}: bad field-name length")
    (length,) = _int32s(buf, els[0], order)
    _expect(els[1], _INT8, "the field names")
    if length <= 0 or els[1][2] % length:
        raise _Bad(f"structure at byte {at}: field names do not fit their length {length}")
    _children(buf, els[2:], (els[1][2] // length) * n, order, depth, at)


def _matrix(buf: bytes, start: int, stop: int, order: str, depth: int) -> None:
    """Check one miMATRIX payload ``buf[start:stop]``."""
    if depth > _MAX_DEPTH:
        raise _Bad("matrices nested too deep")
    at = start - 8
    els = _elements(buf, start, stop, order, top=False)
    if not els:
        return  # an empty matrix ([] in a cell or a field)
    _expect(els[0], _UINT32, "the array flags")
    if els[0][2] != 8:
        raise _Bad(f"matrix at byte {at}: bad array flags")
    (flags,) = struct.unpack_from(order + "I", buf, els[0][1])
    mclass, is_complex = flags & 0xFF, (flags >> 11) & 1
    if mclass == _OPAQUE:  # name, type and class strings, then a matrix: framing only
        for el in els[1:]:
            if el[0] == _MATRIX:
                _matrix(buf, el[1], el[1] + el[2], order, depth + 1)
        return
    if not 1 <= mclass <= 16 or len(els) < 3:
        raise _Bad(f"matrix at byte {at}: unknown class {mclass} or missing header")
    _expect(els[1], {_INT32, _UINT32}, "the dimensions")  # some writers use miUINT32
    if els[1][2] < 8 or els[1][2] % 4:
        raise _Bad(f"matrix at byte {at}: bad dimensions")
    dims = _int32s(buf, els[1], order)
    if min(dims) < 0:
        raise _Bad(f"matrix at byte {at}: negative dimension")
    n = math.prod(dims)
    _expect(els[2], {_INT8, 2, 16}, "the name")  # miINT8, miUINT8 or miUTF8
    rest = els[3:]
    if 6 <= mclass <= 15:
        if len(rest) != 1 + is_complex:
            raise _Bad(f"matrix at byte {at}: {len(rest)} data elements, expected {1 + is_complex}")
        for el in rest:
            _expect(el, set(_NUMERIC), "the data")
            if el[2] != n * _NUMERIC[el[0]]:
                raise _Bad(f"matrix at byte {at}: {el[2]} data bytes for {n} values")
    elif mclass == _CHAR:
        if len(rest) != 1:
            raise _Bad(f"char array at byte {at}: {len(rest)} data elements")
        _expect(rest[0], _TEXT, "the characters")
    elif mclass == _SPARSE:
        if len(rest) != 3 + is_complex:
            raise _Bad(f"sparse matrix at byte {at}: {len(rest)} data elements")
        for el in rest:
            _expect(el, set(_NUMERIC), "the data")
    elif mclass == _CELL:
        _children(buf, rest, n, order, depth, at)
    elif mclass == _STRUCT:
        _fields(buf, rest, n, order, depth, at)
    elif mclass == _OBJECT:
        if not rest:
            raise _Bad(f"object at byte {at} has no class name")
        _expect(rest[0], _INT8, "the class name")
        _fields(buf, rest[1:], n, order, depth, at)
    else:  # function handle: matrices
        _children(buf, rest, len(rest), order, depth, at)


def mat5_problem(data: bytes) -> str | None:
    """The first structural problem of the MAT v5 file ``data``, or None.

    Parameters
    ----------
    data : bytes
        The whole file (128-byte header, then tagged elements).
    """
    if len(data) < 128:
        return "shorter than the 128-byte header"
    mark = data[126:128]
    if mark not in (b"IM", b"MI"):
        return "no endian indicator in the header"
    order = "<" if mark == b"IM" else ">"
    try:
        for mdtype, start, nbytes, pos in _elements(data, 128, len(data), order, top=True):
            if mdtype == _COMPRESSED:
                try:
                    inner = zlib.decompress(data[start : start + nbytes])
                except zlib.error as exc:
                    raise _Bad(f"damaged compressed data at byte {pos} ({exc})") from None
                for el in _elements(inner, 0, len(inner), order, top=False):
                    _expect(el, _MATRIX, "a compressed variable")
                    _matrix(inner, el[1], el[1] + el[2], order, 1)
            elif mdtype == _MATRIX:
                _matrix(data, start, start + nbytes, order, 1)
            else:
                raise _Bad(f"top-level element at byte {pos} is not a variable (data type {mdtype})")
    except _Bad as exc:
        return str(exc)
    return None
