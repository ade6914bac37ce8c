"""Frame sequences on a Dask cluster: a per-frame task over hundreds of files, resumable.

``engine.run_frames`` runs a :class:`~jetsolve.cluster.engine.FrameTask` over a list of input
files on a ``dask.distributed`` cluster (a LocalCluster, or an existing scheduler's), in chains
of consecutive frames so that each frame can start from its predecessor's output; ``manifest``
holds the hashes and sidecars that make a rerun skip what is done, and the atomic writes;
``connection`` opens the cluster. The tasks: ``project_frames`` (fit particles, write .jetz),
``deform_frames`` (a designed flow applied to each frame) and ``sample_frames`` (numbered frames
of a moving field sampled from one scene file, ``jetsolve sample --frames``).
"""
