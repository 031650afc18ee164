"""Reading files that may come from someone else: bounded, regular, data only.

pyoptc's users exchange problems, studies, plans, result folders and URDFs. Reading one of them
must take bounded time and memory and nothing else, so every file pyoptc reads goes through
:func:`read_bytes` / :func:`read_text`: the path is opened once (without waiting on a FIFO), the
open file must be a regular file (not a device such as /dev/zero, a FIFO or a folder) of at most
``max_bytes`` (default :data:`MAX_FILE_BYTES`, 64 MiB; every reading function of the API takes a
``max_bytes=`` to raise it), and a file that grows while it is read is cut off at the limit. Text
is parsed by :func:`bounded_json` (nesting too deep for Python is a ValueError, not a
RecursionError) and :func:`bounded_yaml` (PyYAML's safe loader: no Python objects; aliases, which
can repeat one list a billion times in a few hundred bytes, may not expand a document beyond
:data:`MAX_YAML_NODES` nodes, or beyond its own size when that is larger).

Errors are ValueErrors naming the file and the limit (a missing file stays FileNotFoundError). This
module must not import the rest of pyoptc, write files, or interpret what it reads.
"""
from __future__ import annotations

import json
import os
import stat

#: Largest file read by default [bytes]: problems, studies, plans, result rows, URDFs.
MAX_FILE_BYTES = 64 * 2**20
#: Largest YAML document after its aliases are expanded [nodes] (or its own node count, if larger).
MAX_YAML_NODES = 1_000_000


def read_bytes(path, what: str = "file", max_bytes: int | None = None, *, dir_fd: int | None = None,
               follow_symlinks: bool = True) -> bytes:
    """The bytes of the regular file ``path`` (at most ``max_bytes``, default MAX_FILE_BYTES); ValueError
    for anything else, naming ``what`` and the path. ``dir_fd``: open relative to that folder;
    ``follow_symlinks=False``: a symbolic link is refused (O_NOFOLLOW)."""
    limit = MAX_FILE_BYTES if max_bytes is None else int(max_bytes)
    if limit <= 0:
        raise ValueError(f"max_bytes must be > 0, got {max_bytes!r}")
    name = os.fspath(path)
    if isinstance(name, bytes) and b"\0" in name or isinstance(name, str) and "\0" in name:
        raise ValueError(f"{what}: the path contains a NUL byte")
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | (0 if follow_symlinks else os.O_NOFOLLOW)
    try:
        fd = os.open(name, flags, dir_fd=dir_fd)
    except OSError as error:
        if not follow_symlinks and error.errno == getattr(os, "ELOOP", 40):
            raise ValueError(f"{what} {name!s}: is a symbolic link (refused: it could point anywhere)") from None
        raise
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode) else \
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else "not a regular file"
            raise ValueError(f"{what} {name!s}: is {kind}, not a regular file (refused)")
        if info.st_size > limit:
            raise ValueError(f"{what} {name!s}: {info.st_size} bytes, more than the limit of {limit} "
                             "(max_bytes= raises it)")
        chunks, size = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > limit:
                raise ValueError(f"{what} {name!s}: longer than the limit of {limit} bytes (max_bytes= raises it)")
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_text(path, what: str = "file", max_bytes: int | None = None, **options) -> str:
    """:func:`read_bytes` decoded as UTF-8 (ValueError if it is not text)."""
    try:
        return read_bytes(path, what, max_bytes, **options).decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{what} {os.fspath(path)!s}: not a text file (UTF-8)") from None


def bounded_json(text: str):
    """json.loads(text), with nesting too deep for Python as a ValueError."""
    try:
        return json.loads(text)
    except RecursionError:
        raise ValueError("not valid JSON: nested too deeply") from None


def _expanded_nodes(root, limit: int) -> int:
    """Nodes of the YAML node graph ``root`` with every alias expanded (each shared node counted once per
    use), without expanding it: sizes of shared nodes are memoized; ValueError beyond ``limit`` or for an
    alias inside its own anchor (a recursive document)."""
    import yaml

    def children(node):
        if isinstance(node, yaml.SequenceNode):
            return node.value
        if isinstance(node, yaml.MappingNode):
            return [x for pair in node.value for x in pair]
        return []

    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        if finished:
            open_nodes.discard(key)
            sizes[key] = 1 + sum(sizes[id(c)] for c in children(node))
            if sizes[key] > limit:
                raise ValueError(f"the YAML text expands (through its aliases) beyond {limit} nodes; write the "
                                 "values out, or fewer of them")
        elif key not in sizes:
            if key in open_nodes:
                raise ValueError("the YAML text holds a recursive alias (a list or mapping inside itself)")
            open_nodes.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in children(node) if id(c) not in sizes)
    return sizes.get(id(root), 0)


def bounded_yaml(text: str, max_nodes: int | None = None):
    """yaml.safe_load(text) (the C loader when there is one), after counting the document's nodes with
    its aliases expanded: more than ``max_nodes`` (default MAX_YAML_NODES, or the document's own node
    count if larger) is a ValueError before anything is built."""
    import yaml

    loader_class = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    loader = loader_class(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        composed = _count_composed(node)
        _expanded_nodes(node, max(MAX_YAML_NODES if max_nodes is None else int(max_nodes), composed))
        return loader.construct_document(node)
    except yaml.YAMLError as error:
        raise ValueError(f"not valid YAML: {error}") from None
    except RecursionError:
        raise ValueError("not valid YAML: nested too deeply") from None
    finally:
        loader.dispose()


def _count_composed(root) -> int:
    """Distinct nodes of the graph (what the text itself holds)."""
    import yaml

    seen, stack = set(), [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
        elif isinstance(node, yaml.MappingNode):
            stack.extend(x for pair in node.value for x in pair)
    return len(seen)
