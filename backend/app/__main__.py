"""``python -m app``: serve the app on the configured host and port (``PORT`` overrides)."""

import os

# One BLAS thread: numpy's and scipy's OpenBLAS pools otherwise spin against each other
# between calls (measured in bench/bench_blas.py: a 3D n=50 solve took 371 ms instead of 20 ms).
# Set before numpy loads; the field kernels use numba's own threads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import threading  # noqa: E402

import uvicorn  # noqa: E402

from app.settings import get_settings  # noqa: E402


def _warm_up_kernels() -> None:
    """Compile (or load from numba's cache) the field kernels before the first edit needs them.

    On a new machine the first compile takes 10-15 s; done in the background at start-up,
    the first user does not wait for it.
    """
    import numpy as np

    from jetsolve import fastsum
    from jetsolve.field import JetField

    if not fastsum.AVAILABLE:
        return  # the numpy path needs no compiling
    for dim in (2, 3):
        mu = np.zeros((2, dim, dim))
        mu[1, 0, 1], mu[1, 1, 0] = -1.0, 1.0
        field = JetField(np.eye(2, dim), np.ones((2, dim)), mu, 0.5, backend="numba")
        field.velocity_and_gradient(np.zeros((4, dim)))
        field.velocity_on_grid([np.linspace(-1, 1, 4)] * dim)
    from jetsolve import fast_assembly

    fast_assembly.warm_up()  # the solver's assembly kernels (8 s to compile on a loaded machine)
    _warm_up_tracer()


def _warm_up_tracer() -> None:
    """Compile (or load) the streamline tracer's kernels: both field modes, batches and evenly spaced lines."""
    import numpy as np

    from jetsolve.fast_trace_field import FastField
    from jetsolve.field import JetField
    from jetsolve.streamlines import TraceParams, evenly_spaced_2d, trace_streamlines

    for dim in (2, 3):
        mu = np.zeros((2, dim, dim))
        mu[1, 0, 1], mu[1, 1, 0] = -1.0, 1.0
        field = JetField(np.eye(2, dim), np.ones((2, dim)), mu, 0.5, backend="numba")
        lo, hi = (-1.0,) * dim, (1.0,) * dim
        params = TraceParams(step=0.1, max_steps=8, bounds_min=lo, bounds_max=hi)
        for mode in ("exact", "grid"):
            fast = FastField.for_field(field, mode, lo, hi)
            trace_streamlines(fast, np.zeros((2, dim)), params)
            trace_streamlines(
                fast, np.zeros((2, dim)), TraceParams(method="dopri5", step=0.1, max_steps=8)
            )
            if dim == 2:
                evenly_spaced_2d(fast, params, 0.4, max_lines=2)


def main() -> None:
    """Run uvicorn with the app factory."""
    settings = get_settings()
    threading.Thread(target=_warm_up_kernels, name="warm-up", daemon=True).start()
    uvicorn.run(
        "app.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        # above the session's own limit, so that limit answers with a message, not a close
        ws_max_size=max(16 * 2**20, 2 * settings.max_message_bytes),
        # No permessage-deflate: zlib on every streamline batch (Float32 data, which barely
        # compresses) took 73 ms per frame in a profile of bench/bench_session.py (3D), more than
        # the tracing; on the event loop it also delayed every other message.
        ws_per_message_deflate=False,
    )


if __name__ == "__main__":
    main()
