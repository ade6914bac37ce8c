"""The projection keeps |u_fit - u| at every sample: the error volume the editor slices."""

import numpy as np
import pytest

from jetsolve.field.grid_field import GridField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.jetz_io import stored_field
from jetsolve.fit.projection import project
from jetsolve.fit.projection_options import ProjectionOptions
from jetsolve.formats.jetz import read_jetz

LO, HI = [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]


def _swirl(shape=(10, 8, 6)) -> GridField:
    g = GridSpec(shape, LO, HI)
    x = g.points()
    v = np.stack([-x[:, 1], x[:, 0], 0.3 * np.sin(2 * x[:, 2]) + 0.1 * x[:, 0]], 1)
    return GridField(v.reshape(*shape, 3), LO, HI)


def test_the_error_volume_is_the_error_of_the_stored_particles_at_every_sample():
    data = _swirl()
    result = project(data, ProjectionOptions(particles=27, sigma=0.8))
    vol = result.error_volume
    assert vol.shape == (10, 8, 6) and vol.dtype == np.float32
    # measured again from the .jetz file the result holds
    field = stored_field(read_jetz(result.jetz))
    recon = sample_velocity(field, data.grid, dtype=float)
    want = np.linalg.norm(recon - data.velocity, axis=-1)
    assert np.allclose(vol, want, rtol=1e-5, atol=1e-7 * want.max())
    assert float(vol.max()) == pytest.approx(result.report["max"], rel=1e-5)
    # the middle z slice is what the error slice always was
    assert np.array_equal(result.error_slice, vol[:, :, 3])
    assert np.allclose(result.error_slice, want[:, :, 6 // 2], rtol=1e-5, atol=1e-7 * want.max())


def test_a_2d_error_volume_is_the_whole_grid_and_its_own_slice():
    box = ([-1.0, -1.0], [1.0, 1.0])
    g = GridSpec((16, 12), *box)
    x = g.points()
    data = GridField(np.stack([-x[:, 1], x[:, 0]], 1).reshape(16, 12, 2), *box)
    result = project(data, ProjectionOptions(particles=16, sigma=0.6))
    assert result.error_volume.shape == (16, 12)
    assert result.error_slice is result.error_volume
