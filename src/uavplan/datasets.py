"""The official competition datasets, shipped inside the package.

Two fields of problem F of the 2019 China Postgraduate Mathematical Contest in Modeling (see
``uavplan/data/SOURCE.md``), each as the contest's workbook and as a full-precision CSV. They
are known by name (``gmcm2019-1``, ``gmcm2019-2``) wherever a field file is accepted, and
recognised by their content (:func:`recognise`), so a copy under any file name gets the right
limits.

Examples
--------
>>> from uavplan.datasets import DATASETS, dataset_path
>>> sorted(DATASETS)
['gmcm2019-1', 'gmcm2019-2']
>>> DATASETS["gmcm2019-2"].points
327
>>> dataset_path("gmcm2019-1").name
'gmcm2019-f-dataset1.csv'
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import InstanceError, known

__all__ = ["Dataset", "DATASETS", "SOURCE", "dataset", "dataset_path", "fingerprint", "recognise"]

#: Where the datasets come from (one line; the whole story is in ``data/SOURCE.md``).
SOURCE = ("2019 China Postgraduate Mathematical Contest in Modeling (GMCM 2019), problem F, "
          "attachments 1 and 2")


@dataclass(frozen=True)
class Dataset:
    """One official field.

    Attributes
    ----------
    name : str
        The name accepted in place of a file (``gmcm2019-1``).
    preset : str
        The limits preset the contest gives for it.
    points : int
        Points in the field, A and B included.
    csv, xlsx : str
        File names inside ``uavplan/data``.
    sheet : str
        Sheet name of the contest's workbook.
    attachment : str
        The contest's own file name for the workbook.
    fingerprint : str
        :func:`fingerprint` of the field (ids, kinds, coordinates).
    """

    name: str
    preset: str
    points: int
    csv: str
    xlsx: str
    sheet: str
    attachment: str
    fingerprint: str

    def path(self, file_format: str = "csv") -> Path:
        """Path of the packaged file in ``file_format`` (``csv`` or ``xlsx``)."""
        if file_format not in ("csv", "xlsx"):
            raise InstanceError(f"dataset {self.name}: format must be csv or xlsx, got {file_format!r}")
        return Path(str(resources.files("uavplan").joinpath("data", self.csv if file_format == "csv" else self.xlsx)))


#: The official datasets by name.
DATASETS: dict[str, Dataset] = {
    "gmcm2019-1": Dataset("gmcm2019-1", "gmcm2019-1", 613, "gmcm2019-f-dataset1.csv", "gmcm2019-f-dataset1.xlsx",
                          "data1", "附件1：数据集1-参数1.xlsx", "83435315e9f6605f3e9f5d1c9f0c0f4d"),
    "gmcm2019-2": Dataset("gmcm2019-2", "gmcm2019-2", 327, "gmcm2019-f-dataset2.csv", "gmcm2019-f-dataset2.xlsx",
                          "data2", "附件2：数据集2-终稿.xlsx", "2e65023bbec107bf4f69411c2bf6117c"),
}


def dataset(name: str) -> Dataset:
    """The official dataset called ``name`` (``gmcm2019-1`` or ``gmcm2019-2``); an unknown
    name raises :class:`~uavplan.errors.InstanceError` listing the known ones."""
    return known(DATASETS, name, "dataset", InstanceError)


def dataset_path(name: str, file_format: str = "csv") -> Path:
    """Path of a packaged dataset file."""
    return dataset(name).path(file_format)


def fingerprint(ids: np.ndarray, kinds: np.ndarray, coordinates: np.ndarray) -> str:
    """A digest of a field's ids, kinds and coordinates (first 32 hex digits of SHA-256).

    Two files hold the same field exactly when their fingerprints agree, whatever their
    format or name.
    """
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(ids, dtype="<i8").tobytes())
    digest.update(np.ascontiguousarray(kinds, dtype="i1").tobytes())
    digest.update(np.ascontiguousarray(coordinates, dtype="<f8").tobytes())
    return digest.hexdigest()[:32]


def recognise(ids: np.ndarray, kinds: np.ndarray, coordinates: np.ndarray) -> Dataset | None:
    """The official dataset these arrays hold, or None."""
    if ids.shape[0] not in {item.points for item in DATASETS.values()}:
        return None
    digest = fingerprint(ids, kinds, coordinates)
    for item in DATASETS.values():
        if item.fingerprint == digest:
            return item
    return None
