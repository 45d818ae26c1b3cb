"""Controllers: MPC, constraints, QP solvers; plain numpy/scipy, no JSBSim or flightsim."""
