"""Outputs written through a temporary file keep the permissions an ordinary open gives."""

import os
import stat

import numpy as np
import pytest

from jetsolve.cli.common import write_atomically
from jetsolve.cluster.manifest import write_atomically as write_frame_atomically
from jetsolve.export.fields import export_velocity
from jetsolve.formats.temporary import make_temporary


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield 0o644
    os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_a_temporary_file_is_new_empty_and_not_owner_only(tmp_path, umask_022):
    fd, name = make_temporary(tmp_path, prefix=".out.", suffix=".npz")
    os.close(fd)
    assert os.path.basename(name).startswith(".out.") and name.endswith(".npz")
    assert os.path.getsize(name) == 0
    assert mode(name) == umask_022
    fd2, name2 = make_temporary(tmp_path, prefix=".out.", suffix=".npz")
    os.close(fd2)
    assert name2 != name


@pytest.mark.parametrize("fmt", ["npz", "vti", "fga"])
def test_exported_fields_are_readable_by_the_group_like_any_file(tmp_path, umask_022, fmt):
    v = np.zeros((4, 4, 4, 3))
    out = tmp_path / f"field.{fmt}"
    export_velocity(v, [0, 0, 0], [1, 1, 1], out)
    assert mode(out) == umask_022
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary left


def test_cli_and_cluster_outputs_too(tmp_path, umask_022):
    cli_out = tmp_path / "report.json"
    write_atomically(cli_out, lambda fh: fh.write(b"{}"))
    frame_out = tmp_path / "frame.jetz"
    write_frame_atomically(frame_out, lambda p: p.write_bytes(b"x"))
    assert mode(cli_out) == mode(frame_out) == umask_022
