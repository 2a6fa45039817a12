"""Reading and writing signal buffers: .npy, .csv, .wav and .h5/.hdf5 files.

``load`` turns a file into a :class:`SignalBuffer` (float64, one column per channel); ``save`` writes one back.
Every problem a user can cause (missing file, unknown suffix, corrupt or empty file, a non-numeric CSV cell, NaN …)
raises :class:`ens3.errors.SignalError` naming the file and saying what to do.

Formats
-------
- ``.npy``: a numeric array (T,) or (T, channels), no pickles; carries no rate.
- ``.csv``: comma-separated numbers, one row per sample, optionally one header row of names (skipped); no rate.
- ``.wav``: PCM 8-bit unsigned, 16/24/32-bit signed, or float32/64; PCM is mapped from full scale onto [-1, 1]
  (8-bit ``(x - 128) / 128``, 16-bit ``x / 2**15``, 24-bit ``x / 2**23``, 32-bit ``x / 2**31``); float data is
  taken as it is. The rate comes from the file.
- ``.h5``/``.hdf5``: dataset ``inputs`` (or the one named by ``dataset=``, or the file's only dataset besides
  ``targets`` and those under ``labels/``), optional
  dataset ``targets``, optional group ``labels`` of per-sample datasets, attributes ``rate_hz`` and ``description``
  on the dataset or on the file root (the dataset's win).

``.npy``, ``.csv`` and ``.wav`` hold the inputs only; ``.h5`` keeps targets, labels, rate and description too.
"""

from __future__ import annotations

import os
import struct
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from datareader.buffer import SignalBuffer
from ens3.errors import SignalError, is_whole
from ens3.files import replacing

if TYPE_CHECKING:
    import h5py

SUFFIXES = (".npy", ".csv", ".wav", ".h5", ".hdf5")
_SUPPORTED = ", ".join(SUFFIXES)


def load(
    path: str | os.PathLike[str],
    *,
    n_inputs: int | None = None,
    rate_hz: float | None = None,
    dataset: str | None = None,
) -> SignalBuffer:
    """Read a signal file into a buffer.

    ``n_inputs``: when the file has more columns, the first ``n_inputs`` are inputs and the rest targets.
    ``rate_hz``: the sample rate; given explicitly it wins over the file's own (also for .wav).
    ``dataset``: which HDF5 dataset holds the inputs (.h5/.hdf5 only).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise SignalError(f"{path}: unknown file type {path.suffix or '(no suffix)'!r}; supported are {_SUPPORTED}")
    if not path.exists():
        raise SignalError(f"{path}: no such file; check the path")
    if not path.is_file():
        raise SignalError(f"{path}: is not a file")
    if dataset is not None and suffix not in (".h5", ".hdf5"):
        raise SignalError(f"{path}: dataset={dataset!r} applies to .h5/.hdf5 files only")
    if n_inputs is not None and not is_whole(n_inputs, 1):
        raise SignalError(f"n_inputs must be a positive integer, got {n_inputs!r}")

    targets = None
    file_rate: float | None = None
    description = f"loaded from {path.name}"
    labels: dict[str, np.ndarray] = {}
    if suffix == ".npy":
        data = _read_npy(path)
    elif suffix == ".csv":
        data, header = _read_csv(path)
        if header:
            description += f" (columns: {', '.join(header)})"
    elif suffix == ".wav":
        file_rate, data = _read_wav(path)
    else:
        data, targets, file_rate, file_description, labels = _read_h5(path, dataset)
        if file_description:
            description = file_description

    data = _numeric_columns(path, data, "inputs")
    if targets is not None:
        targets = _numeric_columns(path, targets, "targets")
    if n_inputs is not None:
        if data.shape[1] < n_inputs:
            raise SignalError(
                f"{path}: has {data.shape[1]} column(s) but n_inputs={n_inputs}; "
                "give at most as many inputs as the file has columns"
            )
        if data.shape[1] > n_inputs:
            if targets is not None:
                raise SignalError(
                    f"{path}: has a 'targets' dataset and {data.shape[1]} input columns, more than "
                    f"n_inputs={n_inputs}; either drop n_inputs or the extra columns"
                )
            data, targets = data[:, :n_inputs], data[:, n_inputs:]
    return _buffer(path, data, targets, file_rate if rate_hz is None else rate_hz, description, labels)


def save(buffer: SignalBuffer, path: str | os.PathLike[str]) -> None:
    """Write ``buffer`` to ``path`` in the format its suffix names.

    .npy and .csv (17 significant digits) hold the inputs exactly; .wav holds them as float32 and needs an integer
    ``rate_hz``; .h5/.hdf5 holds inputs, targets, labels, rate and description losslessly.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise SignalError(f"{path}: unknown file type {path.suffix or '(no suffix)'!r}; supported are {_SUPPORTED}")
    if not path.parent.is_dir():
        raise SignalError(f"{path}: the directory {path.parent} does not exist; create it first")
    try:
        with replacing(path, keep_suffix=True) as tmp:  # a crash or Ctrl-C leaves the old file as it was
            if suffix == ".npy":
                np.save(tmp, buffer.inputs, allow_pickle=False)
            elif suffix == ".csv":
                np.savetxt(tmp, buffer.inputs, delimiter=",", fmt="%.17g")
            elif suffix == ".wav":
                _write_wav(buffer, tmp)
            else:
                _write_h5(buffer, tmp)
    except OSError as exc:
        raise SignalError(f"{path}: cannot write the file ({exc.strerror or exc})") from None


# --- readers -------------------------------------------------------------------------------------------------


def _read_npy(path: Path) -> np.ndarray:
    """The array in a .npy file, refusing pickled (object) arrays."""
    try:
        return cast(np.ndarray, np.load(path, allow_pickle=False))
    except (ValueError, OSError, EOFError) as exc:
        raise SignalError(
            f"{path}: not a readable .npy array ({exc}); save it with numpy.save, without pickles"
        ) from None


def _read_csv(path: Path) -> tuple[np.ndarray, list[str]]:
    """The numbers of a CSV file as (T, columns), and the header names if the first row is one."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SignalError(f"{path}: is not a UTF-8 text file; a .csv must hold comma-separated numbers") from None
    rows = [(number, line) for number, line in enumerate(text.splitlines(), 1) if line.strip()]
    header: list[str] = []
    if rows:
        cells = [cell.strip() for cell in rows[0][1].split(",")]
        if not any(_is_number(cell) for cell in cells):
            header = cells
            rows = rows[1:]
    if not rows:
        raise SignalError(f"{path}: holds no samples; give one row of comma-separated numbers per sample")
    try:
        data = np.loadtxt([line for _, line in rows], delimiter=",", dtype=np.float64, comments=None, ndmin=2)
    except ValueError:
        raise _csv_cell_error(path, rows) from None
    return data, header


def _csv_cell_error(path: Path, rows: list[tuple[int, str]]) -> SignalError:
    """The error naming the line and column that made numpy give up (the fast parser does not say)."""
    width = None
    for number, line in rows:
        cells = line.split(",")
        for column, cell in enumerate(cells, 1):
            if not _is_number(cell.strip()):
                return SignalError(
                    f"{path}: line {number}, column {column}: {cell.strip()!r} is not a number; "
                    "every cell after the optional header row must be numeric"
                )
        if width is None:
            width = (number, len(cells))
        elif len(cells) != width[1]:
            return SignalError(
                f"{path}: line {number} has {len(cells)} values but line {width[0]} has {width[1]}; "
                "give every row the same number of columns"
            )
    return SignalError(f"{path}: is not a readable CSV file of numbers")


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _read_wav(path: Path) -> tuple[int, np.ndarray]:
    """The rate and the samples of a WAV file, PCM mapped from full scale onto [-1, 1].

    A file that ends before its header says (scipy only warns, and returns what it got) is refused: a cut-off
    recording is not the signal it claims to be.
    """
    from scipy.io import wavfile

    try:
        with warnings.catch_warnings():
            for message in ("Reached EOF prematurely", "Incomplete chunk ID"):
                warnings.filterwarnings("error", message=message, category=wavfile.WavFileWarning)
            rate, data = wavfile.read(path)
    except wavfile.WavFileWarning as exc:
        raise SignalError(f"{path}: the WAV file is truncated ({exc}); copy or export it again") from None
    except (ValueError, OSError, EOFError, IndexError, KeyError, struct.error) as exc:
        raise SignalError(f"{path}: not a readable WAV file ({exc}); use PCM 8/16/24/32-bit or float WAV") from None
    if data.dtype == np.uint8:
        return rate, (data.astype(np.float64) - 128.0) / 128.0
    if data.dtype.kind == "i":
        # scipy returns 24-bit (and other packed) PCM left-justified in the next wider integer, so dividing by
        # that integer's full scale maps every bit depth exactly: 24-bit x arrives as x * 256 in an int32.
        return rate, data.astype(np.float64) / float(2 ** (8 * data.dtype.itemsize - 1))
    return rate, data.astype(np.float64)


def _read_h5(
    path: Path, dataset: str | None
) -> tuple[np.ndarray, np.ndarray | None, float | None, str, dict[str, np.ndarray]]:
    """Inputs, targets, rate, description and labels of an HDF5 file (see the module docstring)."""
    import h5py

    try:
        with h5py.File(path, "r") as file:
            found = _h5_datasets(file)
            # besides 'inputs', the candidates for the inputs: neither the targets nor a per-sample label
            candidates = [name for name in found if name != "targets" and not name.startswith("labels/")]
            if dataset is not None:
                dataset = dataset.strip("/")
                if dataset not in found:
                    raise SignalError(f"{path}: has no dataset {dataset!r}; datasets found: {_listing(found)}")
                name = dataset
            elif "inputs" in found:
                name = "inputs"
            elif len(candidates) == 1:
                name = candidates[0]
            else:
                raise SignalError(
                    f"{path}: has no dataset 'inputs' and {len(candidates)} datasets to choose from "
                    f"({_listing(candidates)}; 'targets' and 'labels/…' do not count); store the "
                    f"inputs as 'inputs' (or, in Python, name them: datareader.load(path, dataset=NAME))"
                )
            node = file[name]
            inputs = node[()]
            targets = file["targets"][()] if name != "targets" and "targets" in found else None
            labels = {}
            if "labels" in file and isinstance(file["labels"], h5py.Group):
                labels = {key: value[()] for key, value in file["labels"].items() if isinstance(value, h5py.Dataset)}
            attrs = {**dict(file.attrs), **dict(node.attrs)}
    except OSError as exc:
        raise SignalError(f"{path}: not a readable HDF5 file ({exc})") from None
    rate = attrs.get("rate_hz")
    if rate is not None:
        try:
            rate = float(rate)
        except (TypeError, ValueError):
            raise SignalError(f"{path}: attribute rate_hz={rate!r} is not a number of Hz") from None
    description = attrs.get("description", "")
    if isinstance(description, bytes):
        description = description.decode("utf-8", "replace")
    return inputs, targets, rate, str(description), labels


def _h5_datasets(file: h5py.Group) -> list[str]:
    """Paths of every dataset in an open HDF5 file."""
    import h5py

    names: list[str] = []
    file.visititems(lambda name, node: names.append(name) if isinstance(node, h5py.Dataset) else None)
    return names


def _listing(names: list[str]) -> str:
    return ", ".join(repr(name) for name in names) if names else "none"


# --- writers -------------------------------------------------------------------------------------------------


def _write_wav(buffer: SignalBuffer, path: Path) -> None:
    """A float32 WAV file; the WAV header stores the rate as a whole number of Hz."""
    from scipy.io import wavfile

    if buffer.rate_hz is None:
        raise SignalError(f"{path}: a WAV file needs a sample rate but the buffer has none; set rate_hz first")
    if buffer.rate_hz != round(buffer.rate_hz):
        raise SignalError(
            f"{path}: WAV stores a whole number of Hz but the buffer's rate is {buffer.rate_hz}; "
            "resample it or save as .h5"
        )
    data = buffer.inputs.astype(np.float32)
    wavfile.write(path, int(buffer.rate_hz), data[:, 0] if data.shape[1] == 1 else data)


def _write_h5(buffer: SignalBuffer, path: Path) -> None:
    import h5py

    with h5py.File(path, "w") as file:
        file.create_dataset("inputs", data=buffer.inputs)
        if buffer.targets is not None:
            file.create_dataset("targets", data=buffer.targets)
        if buffer.labels:
            group = file.create_group("labels")
            for name, value in buffer.labels.items():
                if value.dtype.kind not in "biuf":
                    raise SignalError(
                        f"{path}: label {name!r} holds {value.dtype} values; only numeric and "
                        "boolean labels can be saved"
                    )
                group.create_dataset(name, data=value)
        if buffer.rate_hz is not None:
            file.attrs["rate_hz"] = buffer.rate_hz
        file.attrs["description"] = buffer.description


# --- assembling ----------------------------------------------------------------------------------------------


def _numeric_columns(path: Path, data: np.ndarray, what: str) -> np.ndarray:
    """``data`` as a non-empty (T, channels) array of real numbers, or a SignalError naming the file."""
    data = np.asarray(data)
    if data.dtype.kind not in "biuf":
        raise SignalError(f"{path}: {what} hold {data.dtype} values, not real numbers")
    if data.ndim == 1:
        data = data[:, None]
    if data.ndim != 2:
        raise SignalError(f"{path}: {what} have shape {data.shape}; expected (T,) or (T, channels)")
    if data.shape[0] == 0 or data.shape[1] == 0:
        raise SignalError(f"{path}: {what} are empty (shape {data.shape}); the file holds no samples")
    return data


def _buffer(
    path: Path,
    inputs: np.ndarray,
    targets: np.ndarray | None,
    rate_hz: float | None,
    description: str,
    labels: dict[str, np.ndarray],
) -> SignalBuffer:
    """A SignalBuffer whose own complaints (NaN, bad rate, label length …) name the file."""
    try:
        return SignalBuffer(inputs, targets, rate_hz=rate_hz, description=description, labels=labels)
    except SignalError as exc:
        raise SignalError(f"{path}: {exc}") from None
