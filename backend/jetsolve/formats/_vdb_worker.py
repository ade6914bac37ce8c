"""OpenVDB reader/writer run under the system Python (see ``vdb.py`` for why).

Usage: ``/usr/bin/python3 -I _vdb_worker.py {probe|write|read|write_frame|read_frame}`` with a JSON
request on stdin; answers one JSON object on stdout.  Arrays travel as raw
little-endian float32 files in C order (NX, NY, NZ, 3).  This file imports
nothing from jetsolve: only the standard library, numpy and pyopenvdb.

``_vdb_worker.py serve`` writes many files with one interpreter (a sequence): each request is
one JSON line (a ``write`` request with ``"bytes": N`` instead of ``"raw"``) followed by N bytes
of the raw float32 grid on stdin; each answer is one JSON line on stdout.  The worker ends when
stdin closes (the parent closed it, or died).  Every file is written under a temporary name in
its folder and renamed, so a failed write leaves nothing at the path.

The process ends with ``os._exit``: the Debian binding (10.0.1) aborts in the
interpreter's finalisation ("PyThreadState_Get: ... GIL is released") after
a grid was written, which would turn a good run into exit status 134.
"""

import json
import os
import signal
import sys
import traceback
import uuid

__all__ = ["main"]


def _answer(obj, code=0):
    sys.stdout.write(json.dumps(obj))
    sys.stdout.flush()
    os._exit(code)


def _probe(_request):
    import numpy
    import pyopenvdb as vdb

    return {"version": ".".join(map(str, vdb.LIBRARY_VERSION)), "numpy": numpy.__version__}


def _write_atomically(vdb, path, grids):
    """``vdb.write`` to a temporary name in the target's folder, then rename. The library creates
    the file (not ``mkstemp``), so it gets the usual permissions rather than owner-only ones."""
    folder, name = os.path.split(path)
    tmp = os.path.join(folder, f".{name}.{os.getpid()}-{uuid.uuid4().hex[:12]}.vdb")
    try:
        vdb.write(tmp, grids=grids)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _write(req):
    import numpy as np

    arr = np.fromfile(req["raw"], dtype="<f4").reshape(tuple(req["shape"]))
    return _write_array(req, arr)


def _write_array(req, arr):
    import pyopenvdb as vdb

    shape = arr.shape
    tol = float(req["tolerance"])
    grid = vdb.Vec3SGrid()
    grid.background = (0.0, 0.0, 0.0)
    grid.copyFromArray(arr, ijk=(0, 0, 0), tolerance=(tol, tol, tol))
    grid.prune(tolerance=(tol, tol, tol))
    grid.name = req["name"]
    grid.gridClass = vdb.GridClass.UNKNOWN
    grid.vectorType = vdb.VectorType.CONTRAVARIANT_RELATIVE
    h = req["voxel_size"]
    t = req["origin"]
    grid.transform = vdb.createLinearTransform(
        [[h[0], 0, 0, 0], [0, h[1], 0, 0], [0, 0, h[2], 0], [t[0], t[1], t[2], 1]]
    )
    for key, value in req["metadata"].items():
        grid[key] = value
    grid["jetfield_index_min"] = (0, 0, 0)
    grid["jetfield_index_max"] = tuple(int(n) - 1 for n in shape[:3])
    _write_atomically(vdb, req["path"], [grid])
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"active_voxels": int(grid.activeVoxelCount()), "peak_rss_bytes": peak}


def _read(req):
    import numpy as np
    import pyopenvdb as vdb

    grids, _ = vdb.readAll(req["path"])
    vec = [g for g in grids if type(g).__name__ == "Vec3SGrid"]
    if req.get("name") is not None:
        vec = [g for g in vec if g.name == req["name"]]
        if not vec:
            names = [f"{g.name} ({type(g).__name__})" for g in grids]
            return {
                "error": f"no Vec3SGrid named {req['name']!r} (grids: {', '.join(names) or 'none'})"
            }
    if not vec:
        names = [f"{g.name} ({type(g).__name__})" for g in grids]
        return {"error": f"no Vec3SGrid in the file (grids: {', '.join(names) or 'none'})"}
    grid = vec[0]
    meta = dict(grid.metadata)
    if "jetfield_index_min" in meta and "jetfield_index_max" in meta:
        lo, hi = meta["jetfield_index_min"], meta["jetfield_index_max"]
    else:
        lo, hi = grid.evalActiveVoxelBoundingBox()
        if grid.activeVoxelCount() == 0:
            return {"error": f"grid {grid.name!r} has no active voxels"}
    lo, hi = [int(x) for x in lo], [int(x) for x in hi]
    shape = [hi[k] - lo[k] + 1 for k in range(3)]
    arr = np.zeros((*shape, 3), dtype=np.float32)
    grid.copyToArray(arr, ijk=tuple(lo))
    arr.astype("<f4").tofile(req["raw"])
    xf = grid.transform
    o = xf.indexToWorld(tuple(lo))
    axes = [
        [
            xf.indexToWorld(tuple(lo[j] + (1 if j == k else 0) for j in range(3)))[c] - o[c]
            for c in range(3)
        ]
        for k in range(3)
    ]
    return {
        "shape": shape,
        "name": grid.name,
        "origin": list(o),
        "axes": axes,
        "linear": bool(xf.isLinear),
        "grid_class": grid.gridClass,
        "vector_type": grid.vectorType,
        "metadata": {
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in meta.items()
            if isinstance(v, (str, int, float, bool, tuple))
        },
    }


def _transform(vdb, h, t):
    return vdb.createLinearTransform(
        [[h[0], 0, 0, 0], [0, h[1], 0, 0], [0, 0, h[2], 0], [t[0], t[1], t[2], 1]]
    )


def _write_frame(req):
    """Several grids on one index box: FloatGrids (scalars) and one Vec3SGrid (velocity)."""
    import numpy as np
    import pyopenvdb as vdb

    shape = tuple(req["shape"])
    grids = []
    for item in req["arrays"]:
        vector = item["kind"] == "vector"
        arr = np.fromfile(item["raw"], dtype="<f4").reshape(shape + ((3,) if vector else ()))
        tol = float(item["tolerance"])
        grid = vdb.Vec3SGrid() if vector else vdb.FloatGrid()
        grid.background = (0.0, 0.0, 0.0) if vector else 0.0
        tolerance = (tol, tol, tol) if vector else tol
        grid.copyFromArray(arr, ijk=(0, 0, 0), tolerance=tolerance)
        grid.prune(tolerance=tolerance)
        grid.name = item["name"]
        if vector:
            grid.vectorType = vdb.VectorType.CONTRAVARIANT_RELATIVE
        grid.gridClass = (
            vdb.GridClass.FOG_VOLUME if item["name"] == "density" else (vdb.GridClass.UNKNOWN)
        )
        grid.transform = _transform(vdb, req["voxel_size"], req["origin"])
        grid["jetfield_index_min"] = (0, 0, 0)
        grid["jetfield_index_max"] = tuple(int(n) - 1 for n in shape)
        grids.append(grid)
    _write_atomically(vdb, req["path"], grids)
    return {"grids": len(grids)}


def _read_frame(req):
    """Every FloatGrid and Vec3SGrid of the file, on the index box they share."""
    import numpy as np
    import pyopenvdb as vdb

    grids, _ = vdb.readAll(req["path"])
    wanted = [g for g in grids if type(g).__name__ in ("FloatGrid", "Vec3SGrid")]
    if not wanted:
        names = [f"{g.name} ({type(g).__name__})" for g in grids]
        return {
            "error": f"no FloatGrid or Vec3SGrid in the file (grids: {', '.join(names) or 'none'})"
        }
    boxes = []
    for g in wanted:
        meta = dict(g.metadata)
        if "jetfield_index_min" in meta and "jetfield_index_max" in meta:
            boxes.append((meta["jetfield_index_min"], meta["jetfield_index_max"]))
        elif g.activeVoxelCount():
            boxes.append(g.evalActiveVoxelBoundingBox())
    if not boxes:
        return {"error": "every grid of the file is empty (no active voxels)"}
    lo = [min(int(b[0][k]) for b in boxes) for k in range(3)]
    hi = [max(int(b[1][k]) for b in boxes) for k in range(3)]
    shape = [hi[k] - lo[k] + 1 for k in range(3)]
    out = []
    first = wanted[0].transform
    for index, g in enumerate(wanted):
        xf = g.transform
        o = xf.indexToWorld(tuple(lo))
        if not xf.isLinear or any(
            abs(a - b) > 1e-9 * (1 + abs(a)) for a, b in zip(o, first.indexToWorld(tuple(lo)))
        ):
            return {"error": f"grid {g.name!r} has another transform than {wanted[0].name!r}"}
        vector = type(g).__name__ == "Vec3SGrid"
        arr = np.zeros(tuple(shape) + ((3,) if vector else ()), dtype=np.float32)
        g.copyToArray(arr, ijk=tuple(lo))
        raw = os.path.join(req["raw_dir"], f"{index}.f32")
        arr.astype("<f4").tofile(raw)
        axes = [
            [
                xf.indexToWorld(tuple(lo[j] + (1 if j == k else 0) for j in range(3)))[c] - o[c]
                for c in range(3)
            ]
            for k in range(3)
        ]
        out.append(
            {
                "name": g.name,
                "kind": "vector" if vector else "scalar",
                "raw": raw,
                "origin": list(o),
                "axes": axes,
            }
        )
    return {"shape": shape, "grids": out}


def _read_exactly(stream, size):
    chunks, left = [], size
    while left:
        chunk = stream.read(left)
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def _serve():
    """Write one file per request until stdin closes; answers go to the original stdout, and
    anything the library prints to fd 1 goes to stderr, so it cannot break an answer line."""
    import numpy as np

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    answers = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    source = sys.stdin.buffer
    while True:
        line = source.readline()
        if not line:
            os._exit(0)
        try:
            req = json.loads(line)
            data = _read_exactly(source, int(req["bytes"]))
        except Exception as exc:  # the stream is out of step: nothing after it can be read
            answers.write(json.dumps({"error": f"bad request: {type(exc).__name__}: {exc}"}))
            answers.write("\n")
            answers.flush()
            os._exit(1)
        if data is None:
            os._exit(0)  # the parent went away mid-frame
        try:
            arr = np.frombuffer(data, dtype="<f4").reshape(tuple(req["shape"])).copy()
            result = _write_array(req, arr)
        except Exception as exc:  # this file failed; the next one may not
            result = {"error": f"{type(exc).__name__}: {exc}",
                      "trace": traceback.format_exc(limit=3)}  # fmt: skip
        answers.write(json.dumps(result) + "\n")
        answers.flush()


def main():
    if sys.argv[1:] == ["serve"]:
        _serve()
    try:
        command = sys.argv[1]
        request = json.loads(sys.stdin.read() or "{}")
        handler = {
            "probe": _probe,
            "write": _write,
            "read": _read,
            "write_frame": _write_frame,
            "read_frame": _read_frame,
        }[command]
        result = handler(request)
    except Exception as exc:  # reported to the caller, which raises a clean error
        _answer(
            {"error": f"{type(exc).__name__}: {exc}", "trace": traceback.format_exc(limit=3)}, 1
        )
    _answer(result, 1 if "error" in result else 0)


if __name__ == "__main__":
    main()
