"""File formats: one module per format, read and write only, no physics."""

from eostool.formats.registry import (
    FormatSpec,
    detect,
    formats,
    get,
    read_table,
    write_table,
)

__all__ = ["FormatSpec", "detect", "formats", "get", "read_table", "write_table"]
