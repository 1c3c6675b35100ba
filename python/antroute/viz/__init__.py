"""The figures: shared helpers (:mod:`~antroute.viz.common`), the map and its route
(:mod:`~antroute.viz.map`), terrain (:mod:`~antroute.viz.terrain`), a flight
(:mod:`~antroute.viz.flight`) and a comparison of planners (:mod:`~antroute.viz.compare`)."""
