"""What ``ics``, ``analysis`` and ``pipelines`` share: the atomic file writer (:mod:`toolbox.atomic`)
and the engine's own description of itself (:mod:`toolbox.engine`: the scheme list of
``arena list``, the study's engine stamp from the engine sources' content)."""
