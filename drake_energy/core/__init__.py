"""The package's plain-Python base (layer 0: imports nothing of the package).

``errors`` (:class:`InputError`, documents read with errors that name the file),
``progress`` (stages and the said lines), ``interpolation`` (the inputs' holds between
knots, found by name), ``lazy`` (names that load their modules when first used), ``units`` (how a
printed line says a distance) and ``aliases`` (the old module paths, kept one release).
"""
