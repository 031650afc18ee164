"""The folder of compiled NLP blocks (pyoptc.ocp.compiled) and the libraries in it it can vouch for.

A compiled block is a shared library, and loading one (dlopen) runs its code. So a library is
loaded only when this user compiled it, which a manifest in the folder records: for each library
file, an HMAC-SHA256 of its bytes under a key of this user's (32 random bytes in
``~/.cache/pyoptc/cache.key``, or ``$PYOPTC_CACHE_KEY``, created with mode 0600). A library that
someone else planted, a copied cache folder (with its manifest), a file changed after it was
compiled: none of them matches, and each is compiled again into a fresh file, with a warning, and
never loaded. The folder and everything read in it must be owned by this user and not writable by
the group or others (else another user could replace a file after it is checked), and nothing is
followed through a symbolic link (lstat, O_NOFOLLOW): a link is refused as a folder, and a library
or manifest that is a link is not vouched for. The manifest is rewritten atomically (a temporary file
in the folder, O_EXCL | O_NOFOLLOW, then os.replace) under a lock, so concurrent compilers add
their entries without losing others'. Checking costs a SHA-256 of each library loaded (about 2 ms
per MB).

This module keeps the folder and the manifest; it must not generate, compile or load code itself.
"""
from __future__ import annotations

import contextlib
import hashlib
import hmac
import json
import os
import stat
from pathlib import Path

from .._files import read_bytes

MANIFEST = "manifest.json"
_LOCK = ".manifest.lock"
_FORMAT = "pyoptc compiled-block manifest"
_KEY_BYTES = 32
_MAX_LIBRARY_BYTES = 1 << 30  # (a library read to be hashed: bounded like any file)


def key_path() -> Path:
    """$PYOPTC_CACHE_KEY, or ~/.cache/pyoptc/cache.key: where this user's key lives."""
    return Path(os.environ.get("PYOPTC_CACHE_KEY") or Path.home() / ".cache/pyoptc/cache.key")


def _owned_private(info: os.stat_result) -> bool:
    return info.st_uid == os.getuid() and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def private_folder(path) -> Path:
    """``path`` as a folder only this user writes (created with mode 0700 if missing); ValueError if it
    is a symbolic link, not a folder, someone else's or writable by the group or others."""
    path = Path(path)
    if not os.path.lexists(path):
        path.mkdir(parents=True, exist_ok=True, mode=0o700)
    info = os.lstat(path)
    if stat.S_ISLNK(info.st_mode) or not stat.S_ISDIR(info.st_mode):
        kind = "a symbolic link" if stat.S_ISLNK(info.st_mode) else "not a folder"
        raise ValueError(f"compile=True: the cache folder {path} is {kind} (refused: libraries are loaded from it); "
                         "give cache_dir= a folder of your own")
    if not _owned_private(info):
        whose = "not yours" if info.st_uid != os.getuid() else "writable by others"
        raise ValueError(f"compile=True: the cache folder {path} is {whose} (mode {stat.S_IMODE(info.st_mode):o}): "
                         f"another user could replace a library in it. Use chmod go-w {path}, or give cache_dir= a "
                         "folder only you can write")
    return path


def _read_own_file(path: Path, what: str, max_bytes: int) -> bytes | None:
    """The bytes of ``path`` if it is a regular file of this user's, not writable by others, not a link;
    else None."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISREG(info.st_mode) or not _owned_private(info):
        return None
    try:
        return read_bytes(path, what, max_bytes, follow_symlinks=False)
    except (OSError, ValueError):
        return None


def user_key() -> bytes:
    """This user's key (created on first use: mode 0600, its folder 0700)."""
    path = key_path()
    key = _read_own_file(path, "cache key", 1024)
    if key is not None and len(key) == _KEY_BYTES and not os.lstat(path).st_mode & 0o077:
        return key
    if os.path.lexists(path):
        raise ValueError(f"compile=True: {path} is not a key of yours (a {_KEY_BYTES}-byte file owned by you, mode 0600, "
                         "not a link); remove it to have a new one made")
    private_folder(path.parent)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    except FileExistsError:  # (another process made it first)
        return user_key()
    with os.fdopen(fd, "wb") as f:
        f.write(os.urandom(_KEY_BYTES))
        f.flush()
        os.fsync(f.fileno())
    return user_key()


def digest(key: bytes, data: bytes) -> str:
    """HMAC-SHA256 of ``data`` under ``key`` (hex): what the manifest holds for a library."""
    return hmac.new(key, data, hashlib.sha256).hexdigest()


def read_manifest(folder: Path) -> dict[str, str]:
    """{library file name: digest} of the folder's manifest ({} if it is missing, not this user's or not
    a manifest: then nothing in the folder is vouched for)."""
    data = _read_own_file(folder / MANIFEST, "manifest", 64 * 2**20)
    try:
        d = json.loads(data) if data is not None else {}
    except ValueError:
        return {}
    libraries = d.get("libraries") if isinstance(d, dict) and d.get("format") == _FORMAT else None
    if not isinstance(libraries, dict):
        return {}
    return {k: v for k, v in libraries.items() if isinstance(k, str) and isinstance(v, str)}


def vouched(folder: Path, name: str, manifest: dict[str, str], key: bytes) -> str | None:
    """None when the library ``folder/name`` may be loaded (its bytes' digest is the manifest's), else why
    not (missing, not a regular file of this user's, changed, unknown)."""
    path = folder / name
    if not os.path.lexists(path):
        return "missing"
    data = _read_own_file(path, "library", _MAX_LIBRARY_BYTES)
    if data is None:
        return "not a regular file of yours that only you can write (or a symbolic link)"
    if name not in manifest:
        return "not in the manifest of libraries compiled by you"
    if not hmac.compare_digest(manifest[name], digest(key, data)):
        return "its content differs from what you compiled"
    return None


@contextlib.contextmanager
def _locked(folder: Path):
    import fcntl

    fd = os.open(folder / _LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0), 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def record(folder: Path, digests: dict[str, str]) -> None:
    """Add {library file name: digest} to the folder's manifest (atomically, under its lock)."""
    with _locked(folder):
        manifest = {**read_manifest(folder), **digests}
        text = json.dumps({"format": _FORMAT, "version": 1, "libraries": dict(sorted(manifest.items()))}, indent=1)
        tmp = folder / f".{MANIFEST}.{os.getpid()}.tmp"
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
        try:
            with os.fdopen(fd, "w") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, folder / MANIFEST)
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
