"""The torch.save archives of the learned baselines (DQN and PPO checkpoints): one owner for what makes a file safe
to hand to ``torch.load`` and for how one is written.

A checkpoint module keeps what is its own (its format tag, fields, shapes and messages) and calls
:func:`read` for the bytes: the file is checked by its content before torch reads a byte of tensor data (a regular
file, not empty, below a size limit, a zip archive whose members are stored, not compressed, and declare no more
than the archive holds, so that a zip bomb is refused by its declared sizes before anything is inflated), then
loaded with ``weights_only=True`` (no arbitrary objects are built).  Every refusal goes through the caller's
``refuse(reason)``, so the error names the caller's file type; no message echoes the file's contents beyond a
short, escaped member name.
"""

from __future__ import annotations

import os
import pickle
import stat
import zipfile
from pathlib import Path
from typing import Callable

from marinetraffic.confined import shown_cell
from marinetraffic.extras import require
from marinetraffic.files import atomic_path

torch = require("torch", "the learned baselines")

MAX_MEMBERS = 4096


class ArchiveError(ValueError):
    """A file is not a usable checkpoint of ``family`` (set by each checkpoint module's subclass); the message
    says why, naming the file and never echoing its contents."""

    family = "learned-baseline"

    def __init__(self, path, reason: str):
        self.path, self.reason = str(path), reason
        super().__init__(f"{path}: not a usable marinetraffic {self.family} checkpoint: {reason}")


def save(data: dict, path: str | os.PathLike) -> Path:
    """Write atomically (:func:`marinetraffic.files.atomic_path`): an interrupted save leaves the old file."""
    path = Path(path)
    with atomic_path(path) as tmp:
        torch.save(data, tmp)
    return path


def shipped_names(shipped_dir: Path) -> list[str]:
    return sorted(p.stem for p in shipped_dir.glob("*.pt"))


def resolve(name_or_path: str | os.PathLike, shipped_dir: Path, what: str) -> Path:
    """A shipped checkpoint by name (a bare name without ``.pt``) or a path; ``what`` names the kind in the error
    (``"DQN checkpoint"``)."""
    text = str(name_or_path)
    shipped = shipped_dir / f"{text}.pt"
    if os.sep not in text and "/" not in text and not text.endswith(".pt") and shipped.exists():
        return shipped
    path = Path(text).expanduser()
    if path.exists():
        return path
    names = ", ".join(shipped_names(shipped_dir)) or "none"
    raise FileNotFoundError(f"no {what} {text!r}: neither a file nor a shipped checkpoint (shipped: {names})")


def read(path: Path, refuse: Callable[[str], Exception], *, max_bytes: int, mmap: bool = True):
    """The object a checked torch.save archive holds; ``refuse(reason)`` builds the error raised otherwise.

    ``mmap``: tensors stay views of the (size-checked) file until the caller has validated their shapes."""
    if path.is_dir():
        raise refuse("it is a directory")
    _sniff(path, refuse, max_bytes)
    try:
        return torch.load(path, map_location="cpu", weights_only=True, mmap=mmap)
    except pickle.UnpicklingError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise refuse(f"it holds objects that weights_only loading refuses to build ({first})") from None
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile) as exc:
        raise refuse(f"torch cannot read it ({type(exc).__name__}: {str(exc)[:160]})") from None


def _sniff(path: Path, refuse, max_bytes: int) -> None:
    """Refuse by content what torch.load would refuse with an obscure message (or read at great cost)."""
    info = path.stat()
    if not stat.S_ISREG(info.st_mode):
        raise refuse("it is not a regular file (a device, FIFO or socket)")
    size = info.st_size
    if size == 0:
        raise refuse("the file is empty")
    if size > max_bytes:
        raise refuse(f"it is {size} bytes, above the limit of {max_bytes} bytes")
    with open(path, "rb") as fh:
        head = fh.read(64)
    if head.lstrip()[:1] in (b"{", b"["):
        raise refuse("it is a JSON document, not a torch.save archive")
    if head[:4] != b"PK\x03\x04":
        if head[:1] == b"\x80":
            raise refuse("it is a bare pickle (or a legacy torch file), not a torch.save zip archive")
        raise refuse(f"it is not a torch.save zip archive (starts with {head[:8]!r})")
    try:
        with zipfile.ZipFile(path) as zf:
            _check_members(zf.infolist(), size, refuse)  # before testzip, which would inflate every member
            names = zf.namelist()
            bad = zf.testzip()
    except zipfile.BadZipFile as exc:
        raise refuse(f"the zip archive is truncated or corrupt ({exc})") from None
    if bad is not None:
        raise refuse(f"the zip archive is corrupt (member {shown_cell(bad)} fails its CRC check)")
    if "_stable_baselines3_version" in names or ("policy.pth" in names and "data" in names):
        raise refuse("it is a Stable-Baselines3 model zip; load it with stable_baselines3, or train a "
                     "marinetraffic policy")
    if not any(n.endswith("/data.pkl") or n == "data.pkl" for n in names):
        raise refuse("it is a zip archive but not one written by torch.save (no data.pkl)")


def _check_members(members, archive_size: int, refuse) -> None:
    """torch.save writes stored (uncompressed) members, so no member can be larger than the archive."""
    if len(members) > MAX_MEMBERS:
        raise refuse(f"the archive has {len(members)} members, above the limit of {MAX_MEMBERS}")
    total = 0
    for member in members:
        shown = shown_cell(member.filename)
        if member.compress_type != zipfile.ZIP_STORED:
            raise refuse(f"archive member {shown} is compressed; torch.save stores members uncompressed")
        if member.file_size > archive_size or member.compress_size > archive_size:
            raise refuse(f"archive member {shown} declares {member.file_size} bytes, more than the "
                         f"{archive_size}-byte archive holds")
        total += member.file_size
    if total > archive_size:
        raise refuse(f"the archive's members declare {total} bytes, more than the {archive_size}-byte archive holds")
