"""One layout per packed array: the kernels read flat float arrays, and each array's layout is written once,
as a :class:`Layout` table of named fields (name, size, meaning with its unit). The table yields both the
integer offsets the kernels inline (module constants, which numba compiles in) and the slices the systems
use, and packs a settings array from named values, so no offset is written twice and no kernel reads
``x[4]``."""

from collections.abc import Sequence

import numpy as np


class Layout:
    """The fields of one packed array, end to end: ``fields`` is ``(name, size, meaning)`` per field."""

    def __init__(self, name: str, fields: Sequence[tuple[str, int, str]]):
        self.name = name
        self.fields = tuple(fields)
        self.offsets: dict[str, int] = {}
        self.sizes: dict[str, int] = {}
        offset = 0
        for field, size, _ in self.fields:
            if field in self.offsets:
                raise ValueError(f"layout {name!r} names field {field!r} twice")
            self.offsets[field], self.sizes[field] = offset, size
            offset += size
        self.size = offset

    def offset(self, field: str) -> int:
        """Where ``field`` starts."""
        return self.offsets[field]

    def slice(self, field: str) -> slice:
        """The slice of ``field`` (a system's view of the array)."""
        return slice(self.offsets[field], self.offsets[field] + self.sizes[field])

    def pack(self, **values) -> np.ndarray:
        """The array with each field set from the keyword of its name (every field, each of its size);
        ValueError naming a missing, unknown or mis-sized field."""
        unknown = sorted(set(values) - set(self.offsets))
        missing = [field for field in self.offsets if field not in values]
        if unknown or missing:
            raise ValueError(f"layout {self.name!r}: unknown fields {unknown}, missing fields {missing}")
        out = np.empty(self.size)
        for field, value in values.items():
            part = np.asarray(value, dtype=float).reshape(-1)
            if part.size != self.sizes[field]:
                raise ValueError(
                    f"layout {self.name!r}: {field} must hold {self.sizes[field]} numbers, got {part.size}"
                )
            out[self.slice(field)] = part
        return out

    def table(self) -> str:
        """The layout as a Markdown table (offset, field, size, meaning)."""
        rows = [f"| {self.offsets[f]} | `{f}` | {s} | {meaning} |" for f, s, meaning in self.fields]
        return "\n".join(["| offset | field | size | meaning |", "|---|---|---|---|", *rows])
