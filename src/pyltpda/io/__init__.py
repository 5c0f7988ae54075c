"""Files: the native format, text/CSV and HDF5."""

from pyltpda.io.hdf5 import export_hdf5, import_hdf5
from pyltpda.io.native import load, load_all, read_bytes, save, write_bytes
from pyltpda.io.text import export_text, import_text

__all__ = ["export_hdf5", "export_text", "import_hdf5", "import_text", "load", "load_all",
           "read_bytes", "save", "write_bytes"]
