"""Stored results: the snapshots.h5 contract (:mod:`~rombench.io.snapshots`), atomic files
and checked HDF5 arrays (:mod:`~rombench.io.files`), ParaView outputs
(:mod:`~rombench.io.vtk`). This module gathers their public functions: ``from rombench
import io`` then ``io.read_snapshots(...)``.
"""

from rombench.errors import ResultFileError, SnapshotError
from rombench.io.files import atomic_write_text, git_commit, read_arrays_h5, write_arrays_h5
from rombench.io.snapshots import Snapshots, read_snapshots, write_snapshots
from rombench.io.vtk import write_pvd, write_vtu

__all__ = [
    "ResultFileError",
    "SnapshotError",
    "Snapshots",
    "atomic_write_text",
    "git_commit",
    "read_arrays_h5",
    "read_snapshots",
    "write_arrays_h5",
    "write_pvd",
    "write_snapshots",
    "write_vtu",
]
