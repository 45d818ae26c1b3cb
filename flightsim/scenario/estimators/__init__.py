"""Estimator kinds: one module per kind, each registered in ``ESTIMATORS``.

A kind's module defines its spec (deriving from :class:`flightsim.scenario.fdd.EstimatorSpec`)
and registers a :class:`~flightsim.scenario.registry.Kind` with

``parse(block, at, states, inputs, common) -> spec``
    its own keys of the ``estimator`` block (``common``: the already-read common keys, to pass
    on to the spec);
``dump(spec) -> dict``
    its own keys back;
``build(spec, model, dt_s) -> controllers.fdd.FaultEstimator``
    the estimator on the loop's continuous model at ``dt_s`` (C = I);
``traits``
    ``keys`` (its own YAML keys) and ``required`` (those that must be given).
"""
