"""Fields that change over a shot: particle states keyed at times and interpolated between them,
and the velocity u(x, t) they give to every consumer (streamlines at a time, deformation,
sequence exports)."""
