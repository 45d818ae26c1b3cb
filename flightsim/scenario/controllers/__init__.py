"""Controller types: one module per type, each registered in ``CONTROLLERS``.

A controller type's module defines its loop settings (a frozen dataclass deriving from
:class:`~flightsim.scenario.controllers._common.LoopSpec`) and registers a
:class:`~flightsim.scenario.registry.Kind` with

``parse(block, at, loop, info) -> spec``
    the loop block of the YAML (``at``: its key path; ``info``: the loop model's names);
``dump(spec) -> dict``
    the block back, every default filled in;
``build(model, spec, dt_s, limits) -> LoopLaw``
    the law on the loop's continuous model at the controller's ``dt_s`` (``limits``: the
    loop's actuator limits as deviations from the model's trim, or None);
``traits``
    ``reports_qp`` (an MPC whose steps return QP diagnostics and that may carry an estimator,
    a reconfiguration and a dither).
"""
