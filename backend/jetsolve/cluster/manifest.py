"""What makes a sequence run resumable: content hashes, per-output sidecars, atomic writes.

Every output ``NAME`` gets a sidecar ``NAME.json`` written after it, holding the sha256 of the
input file's bytes, of the task's options and of the output's bytes. An output is up to date
when its sidecar names the same input and options hashes and the output still has the bytes the
sidecar describes; anything else (no sidecar, a damaged one, an edited output) is redone.
Outputs and sidecars are written to a temporary name in the output folder, then renamed, so a
killed writer leaves the previous file or none, never half of one.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import threading
from collections.abc import Callable
from pathlib import Path

from jetsolve.formats.temporary import make_temporary

__all__ = [
    "MANIFEST_FORMAT",
    "Sidecar",
    "file_sha256",
    "latest_only",
    "options_sha256",
    "read_sidecar",
    "remove_stale_temporaries",
    "sidecar_path",
    "sidecar_record",
    "up_to_date",
    "write_atomically",
    "write_json_atomically",
]

MANIFEST_FORMAT = "jetsolve-frame-manifest"
MANIFEST_VERSION = 1
_CHUNK = 1 << 20
_TEMP_MARK = ".part-"


def file_sha256(path) -> str:
    """Hex sha256 of a file's bytes, read in 1 MiB pieces."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(_CHUNK):
            digest.update(block)
    return digest.hexdigest()


def latest_only(build: Callable) -> Callable:
    """``build(*key)`` kept for the latest key only, in this process: a worker runs one scene
    at a time, keyed by its path, hash and options.  Threads asking at once wait for one
    build."""
    lock, cache = threading.Lock(), {}

    @functools.wraps(build)
    def cached(*key):
        with lock:
            if key not in cache:
                cache.clear()
                cache[key] = build(*key)
            return cache[key]

    return cached


def options_sha256(task_kind: str, options: dict) -> str:
    """Hex sha256 of the task's kind and options as canonical JSON (sorted keys)."""
    text = json.dumps({"task": task_kind, "options": options}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def sidecar_path(output: Path) -> Path:
    return Path(output).with_name(Path(output).name + ".json")


#: A sidecar as read: the JSON object written beside an output.
Sidecar = dict


def read_sidecar(output: Path) -> Sidecar | None:
    """The sidecar of ``output`` as a dict, or None when missing or not ours."""
    try:
        data = json.loads(sidecar_path(output).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        return None
    return data


def up_to_date(output: Path, task_kind: str, input_sha: str, options_sha: str) -> Sidecar | None:
    """The sidecar when ``output`` was made from these input bytes and options and is intact."""
    side = read_sidecar(output)
    if side is None or side.get("version") != MANIFEST_VERSION:
        return None
    if (side.get("task"), side.get("inputSha256"), side.get("optionsSha256")) != (
        task_kind,
        input_sha,
        options_sha,
    ):
        return None
    try:
        if Path(output).stat().st_size != side.get("outputBytes"):
            return None
        if file_sha256(output) != side.get("outputSha256"):
            return None
    except OSError:
        return None
    return side


def _temporary(path: Path) -> Path:
    """A new empty file beside ``path`` whose name keeps the suffix (writers choose by it)."""
    fd, tmp = make_temporary(path.parent, prefix=f".{path.name}{_TEMP_MARK}", suffix=path.suffix)
    os.close(fd)
    return Path(tmp)


def write_atomically(path, write: Callable[[Path], object]):
    """Call ``write(temporary_path)``, then rename the temporary file to ``path``.

    Returns what ``write`` returned; on any exception the temporary file is removed and
    ``path`` is left as it was.
    """
    path = Path(path)
    tmp = _temporary(path)
    try:
        result = write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return result


def write_json_atomically(path, data) -> None:
    text = json.dumps(data, indent=1, sort_keys=False) + "\n"
    write_atomically(path, lambda tmp: tmp.write_text(text))


def remove_stale_temporaries(folder, outputs) -> int:
    """Delete the temporary files a killed writer left for ``outputs`` (and their sidecars)
    in ``folder``; how many."""
    names = set()
    for output in outputs:
        names.update((Path(output).name, sidecar_path(Path(output)).name))
    removed = 0
    for entry in os.scandir(folder):
        owner, mark, _ = entry.name.partition(_TEMP_MARK)
        if mark and owner.startswith(".") and owner[1:] in names:
            Path(entry.path).unlink(missing_ok=True)
            removed += 1
    return removed


def sidecar_record(
    *,
    task_kind: str,
    source: Path,
    input_sha: str,
    options_sha: str,
    output: Path,
    outcome: dict,
) -> Sidecar:
    """The sidecar of a freshly written output (hashes its bytes)."""
    return {
        "format": MANIFEST_FORMAT,
        "version": MANIFEST_VERSION,
        "task": task_kind,
        "input": str(source),
        "inputSha256": input_sha,
        "optionsSha256": options_sha,
        "output": Path(output).name,
        "outputBytes": Path(output).stat().st_size,
        "outputSha256": file_sha256(output),
        **outcome,
    }
