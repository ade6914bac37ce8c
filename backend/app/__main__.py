"""``python -m app``: serve the app on the configured host and port (``PORT`` overrides)."""

import os

# One BLAS thread: numpy's and scipy's OpenBLAS pools otherwise spin against each other between
# calls and slow small solves many times over (bench/bench_blas.py). Set before numpy loads; the
# field kernels use numba's own threads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
import threading  # noqa: E402

import uvicorn  # noqa: E402

import jetsolve  # noqa: E402
from app.core.settings import get_settings  # noqa: E402


def main() -> None:
    """Run uvicorn with the app factory."""
    settings = get_settings()
    # A thread that wants the GIL waits up to this long for the one running Python: 1 ms instead
    # of 5 lets the event loop and a small session's job through while another session parses
    # or validates a large scene (bench/security_resources.py, flood).
    sys.setswitchinterval(0.001)
    # compile the numba kernels in the background, so the first user does not wait for them
    threading.Thread(target=jetsolve.warm_up, name="warm-up", daemon=True).start()
    uvicorn.run(
        "app.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        # above the session's own limit, so that limit answers with a message, not a close
        ws_max_size=max(16 * 2**20, 2 * settings.max_message_bytes),
        # messages read ahead of the session (each up to ws_max_size): a flood waits in TCP
        ws_max_queue=2,
        # a client that stops answering pings is dropped (one that stops reading while output
        # waits is closed by the session's send timeout: these pings wait behind the output)
        ws_ping_interval=20.0,
        ws_ping_timeout=20.0,
        # No permessage-deflate: zlib on every streamline batch (Float32 data, which barely
        # compresses) costs more than the tracing (bench/bench_session.py, 3D), and on the event
        # loop it delays every other message.
        ws_per_message_deflate=False,
    )


if __name__ == "__main__":
    main()
