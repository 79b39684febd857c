"""Fast float parsing of large text files with Apache Arrow's CSV reader, where pyarrow is installed.

`np.fromstring` converts about a million decimal numbers a second here;
Arrow's reader converts them with the `fast_float` algorithm (correctly
rounded, so to the same float64 bits) several times faster
(docs/performance.md). `fast_floats` is tried first by
`lepp.triangulation.parse_numbers` for float input; it gives None, and the
caller parses with NumPy as before, wherever it is not sure to give exactly
what NumPy would:

- below `ARROW_PARSE_MIN_BYTES` (env `LEPP_ARROW_PARSE_MIN`; a huge value
  turns it off): the import of pyarrow costs more than it saves;
- where pyarrow is not installed (`pip install lepp[fast]`) or fails to import;
- where the text holds any byte other than digits, `+ - . e E` and
  whitespace (no `inf`, `nan`, hexadecimal or other spellings reach Arrow);
- where Arrow refuses any token (a lone `e`, `1e`, `+1` in some versions,
  a value out of float64's range in others): NumPy then parses the whole
  text, and its errors are the ones the reader reports.

The text is cut into one token a line (whitespace becomes newlines) and read
as one float64 column with no null values, on Arrow's threads.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["ARROW_PARSE_MIN_BYTES", "fast_floats"]

#: Smallest text (bytes) parsed by Arrow; smaller ones are left to NumPy.
ARROW_PARSE_MIN_BYTES = 1 << 20

_TO_NEWLINES = bytes.maketrans(b" \t\r\v\f", b"\n\n\n\n\n")
_PLAIN = b"0123456789+-.eE \t\n\r\v\f"  # the bytes of whitespace-separated decimal numbers


def _min_bytes() -> int:
    try:
        return int(float(os.environ.get("LEPP_ARROW_PARSE_MIN", ARROW_PARSE_MIN_BYTES)))
    except ValueError:
        return ARROW_PARSE_MIN_BYTES


def fast_floats(raw: bytes) -> np.ndarray | None:
    """The whitespace-separated numbers of `raw` as `(n,)` float64, parsed by Arrow, or None (see the module docs).

    **Arguments:** `raw` bytes without comments. **Returns:** the numbers in
    order, bit for bit what `np.fromstring(raw, sep=" ")` gives, or None
    where the caller must parse `raw` itself. Host, not jittable.
    """
    if len(raw) < _min_bytes() or raw.translate(None, _PLAIN):
        return None
    try:
        import pyarrow as pa
        import pyarrow.csv as csv
    except Exception:  # not installed, or broken: an accelerator never stops a read
        return None
    try:
        table = csv.read_csv(
            pa.BufferReader(raw.translate(_TO_NEWLINES)),
            read_options=csv.ReadOptions(column_names=["x"]),
            parse_options=csv.ParseOptions(ignore_empty_lines=True),
            convert_options=csv.ConvertOptions(column_types={"x": pa.float64()}, null_values=[],
                                               strings_can_be_null=False, quoted_strings_can_be_null=False),
        )
    except (pa.ArrowException, ValueError, TypeError):  # a token Arrow refuses: NumPy decides
        return None
    column = table.column(0)
    if column.null_count:
        return None
    return column.to_numpy().astype(np.float64, copy=False)
