"""Files out and foreign formats: exports (:mod:`~antroute.io.export` and its
:mod:`~antroute.io.writers`), the MovingAI benchmark (:mod:`~antroute.io.movingai`) and atomic
writes (:mod:`~antroute.io.atomic`). Built on :mod:`antroute.api` only."""
