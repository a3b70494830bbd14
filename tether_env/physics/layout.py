"""Named layouts of packed float rows: one declaration gives numba indices and Python slices.

A packed row (the env's episode constants, the kernel's statistics, an observation vector) is a
float64 array whose columns are named fields of fixed width. ``Layout`` builds the column numbers
from the list of (name, width) pairs, so no index is written by hand:

    ROW = Layout("Row", [("e", 1), ("mu", 3), ("c", 1)])
    ROW_COL = ROW.index    # a namedtuple of start columns: ROW_COL.e == 0, .mu == 1, .c == 4
    row[ROW["mu"]]         # slice(1, 4), for Python callers
    ROW.size               # 5

``index`` is a namedtuple of ints, which numba freezes as compile-time constants when a compiled
function reads it as a module global (``prm[ROW_COL.mu + j]``), so compiled and Python code share
it. Its module global is named for the layout with ``_COL`` (``PRM_COL``, ``STAT_COL``, ...).
"""

from __future__ import annotations

from collections import namedtuple
from collections.abc import Iterator, Sequence


class Layout:
    """Contiguous named fields ``(name, width)`` of a packed row, in declaration order."""

    def __init__(self, name: str, fields: Sequence[tuple[str, int]]) -> None:
        starts, widths, column = {}, {}, 0
        for field_name, width in fields:
            if field_name in starts:
                raise ValueError(f"field {field_name!r} declared twice in layout {name!r}")
            if int(width) < 1:
                raise ValueError(f"field {field_name!r} of layout {name!r} needs width >= 1")
            starts[field_name], widths[field_name] = column, int(width)
            column += int(width)
        self.name = name
        self.size = column
        self._starts = starts
        self._widths = widths
        self.index = namedtuple(name, list(starts))(*starts.values())

    def __getitem__(self, field_name: str) -> slice:
        """Columns of ``field_name`` as a slice (a width-1 field gives a one-column slice)."""
        start = self._starts[field_name]
        return slice(start, start + self._widths[field_name])

    def __iter__(self) -> Iterator[str]:
        return iter(self._starts)

    def __contains__(self, field_name: object) -> bool:
        return field_name in self._starts

    def width(self, field_name: str) -> int:
        """Number of columns of ``field_name``."""
        return self._widths[field_name]

    def extended(self, name: str, fields: Sequence[tuple[str, int]]) -> Layout:
        """This layout followed by ``fields`` (same columns for the shared fields)."""
        return Layout(name, [*((f, self._widths[f]) for f in self._starts), *fields])

    def unpack(self, row) -> dict:
        """``{name: row[columns]}`` for one row (width-1 fields as scalars)."""
        return {
            f: (row[self._starts[f]] if self._widths[f] == 1 else row[self[f]])
            for f in self._starts
        }

    def __repr__(self) -> str:
        fields = ", ".join(f"{f}:{self[f].start}-{self[f].stop - 1}" for f in self._starts)
        return f"Layout({self.name!r}, size={self.size}, {fields})"
