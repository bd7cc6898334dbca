"""Columns of the CSV files diffbot writes, as numpy arrays.

The native module hands a numeric column over as packed float64 bytes, which
``numpy.frombuffer`` wraps without a loop over the samples; any other column arrives as
a list of strings.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from . import _diffbot


def _array(kind: str, data: Any) -> np.ndarray:
    if kind == "f8":
        return np.frombuffer(data, dtype="<f8")
    return np.asarray(data, dtype=object)


class Table(Mapping[str, np.ndarray]):
    """A CSV file's columns by name: ``table["x"]`` or ``table.x`` is a numpy array.

    Numeric columns are float64 (an empty cell is NaN); others are arrays of str.
    ``to_pandas()`` gives a DataFrame when pandas is installed.
    """

    def __init__(self, columns: list[tuple[str, str, Any]]):
        self._columns = {name: _array(kind, data) for name, kind, data in columns}

    @classmethod
    def from_csv(cls, text: str) -> Table:
        """The columns of CSV text diffbot wrote (a path file, a track log, a tree...)."""
        return cls(_diffbot.csv_columns(text))

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["_columns"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def rows(self) -> int:
        """How many rows the file has."""
        return len(next(iter(self._columns.values()), ()))

    def to_pandas(self):
        """The columns as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(dict(self._columns))

    def __repr__(self) -> str:
        return f"Table({self.rows} rows: {', '.join(self._columns)})"
