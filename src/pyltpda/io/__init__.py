"""Files: the native format, text/CSV and HDF5."""

from pyltpda.io.native import load, load_all, read_bytes, save, write_bytes

__all__ = ["load", "load_all", "read_bytes", "save", "write_bytes"]
