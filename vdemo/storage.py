"""Files on disk: atomic writes, exclusive folder locks, and loading without running code.

Every file this project reads may come from somebody else (a downloaded checkpoint, a shared
skill folder, a demo dataset), so nothing here unpickles: torch files load with
``weights_only=True``, and memory-mapped TensorDict folders are read from their JSON
``meta.json`` and raw ``.memmap`` files. ``TensorDict.load_memmap`` would unpickle any
non-tensor field it finds, which is why the reader is ours (tensordict has no pickle-free
loader).
"""

from __future__ import annotations

import fcntl
import json
import os
import pickle
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path

import torch
from tensordict import TensorDict

# dtypes a stored tensor may have; anything else is refused rather than interpreted
DTYPES = {str(d): d for d in (torch.float16, torch.float32, torch.float64, torch.int8, torch.int16,
                               torch.int32, torch.int64, torch.uint8, torch.bool)}
_META_KEYS = {"shape", "device", "_type", "_format_version", "_class", "names"}


class StorageError(ValueError):
    """A file or folder is missing, corrupt, locked, or holds what it must not."""


def tmp_sibling(path: Path, tag: str = "tmp") -> Path:
    """A hidden name beside ``path``: loaders skip dot-names, and a rename is atomic there."""
    return path.with_name(f".{path.name}.{tag}-{uuid.uuid4().hex[:8]}")


def write_text_atomic(path: str | Path, text: str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = tmp_sibling(path)
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def save_torch_atomic(obj, path: str | Path) -> Path:
    """torch.save to a temporary file, then rename: a killed writer never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = tmp_sibling(path)
    torch.save(obj, tmp)
    os.replace(tmp, path)
    return path


def load_torch(path: str | Path, what: str = "file"):
    """``torch.load`` of tensors and plain containers only; ``what`` names the file's role."""
    path = Path(path)
    if not path.is_file():
        raise StorageError(f"{what} {path} not found")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise StorageError(f"{what} {path} holds objects other than tensors and plain containers; "
                           "refused, since loading it could run code") from None
    except Exception as err:  # noqa: BLE001 - zip, EOF and format errors all mean the same
        raise StorageError(f"{what} {path} cannot be read (truncated or corrupt: {type(err).__name__})") from None


def replace_dir(new: Path, final: Path) -> None:
    """Put the finished folder ``new`` at ``final``: readers see the old folder or the new one."""
    old = tmp_sibling(final, "old") if final.exists() else None
    if old is not None:
        os.replace(final, old)
    os.replace(new, final)
    if old is not None:
        shutil.rmtree(old)


@contextmanager
def folder_lock(folder: str | Path, what: str):
    """Hold ``<folder>/.lock`` while writing into ``folder``; a second writer is refused at once.
    The kernel drops the lock when the holder dies, so a killed run leaves no stale lock."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise StorageError(f"{folder} is in use: another {what} is writing to it") from None
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def load_tensor_folder(folder: str | Path, allowed: set[str], where: str | None = None) -> TensorDict:
    """A ``TensorDict.memmap`` folder read without pickle. ``allowed``: the dotted keys it may
    hold (``"next.reward"``); any other field, or one that is not a plain tensor, is refused."""
    folder = Path(folder)
    return _read_level(folder, "", allowed, where or str(folder))


def _read_level(folder: Path, prefix: str, allowed: set[str], where: str) -> TensorDict:
    try:
        meta = json.loads((folder / "meta.json").read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise StorageError(f"{where}: {folder / 'meta.json'} cannot be read: {err}") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("shape"), list):
        raise StorageError(f"{where}: {folder / 'meta.json'} is not a TensorDict description")
    fields = {}
    for key, entry in meta.items():
        if key in _META_KEYS:
            continue
        dotted = f"{prefix}{key}"
        if not isinstance(entry, dict) or "/" in key or key.startswith("."):
            raise StorageError(f"{where}: field {dotted!r} is not a tensor field")
        if entry.get("type") == "TensorDict":
            if not any(a.startswith(dotted + ".") for a in allowed):
                raise StorageError(f"{where}: unknown field {dotted!r}; refused")
            fields[key] = _read_level(folder / key, dotted + ".", allowed, where)
            continue
        if dotted not in allowed:
            raise StorageError(f"{where}: unknown field {dotted!r}; refused")
        fields[key] = _read_tensor(folder / f"{key}.memmap", entry, dotted, where)
    return TensorDict(fields, batch_size=list(meta["shape"]))


def _read_tensor(path: Path, entry: dict, key: str, where: str) -> torch.Tensor:
    dtype, shape = DTYPES.get(entry.get("dtype")), entry.get("shape")
    if dtype is None or entry.get("is_nested") or not isinstance(shape, list) or not all(
            isinstance(s, int) and s >= 0 for s in shape):
        raise StorageError(f"{where}: field {key!r} is not a plain tensor ({entry.get('dtype')}, {shape})")
    n = 1
    for s in shape:
        n *= s
    nbytes = n * torch.empty((), dtype=dtype).element_size()
    if not path.is_file() or path.stat().st_size != nbytes:
        raise StorageError(f"{where}: field {key!r} is truncated or missing ({path.name})")
    if n == 0:
        return torch.empty(shape, dtype=dtype)
    return torch.from_file(str(path), shared=False, size=n, dtype=dtype).reshape(shape)
