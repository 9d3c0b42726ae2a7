"""The bond-graph engine: the paper's graphs (toe and ankle pivot), the free graph with the real
geometry, and the Hill muscle's graphs, each built with `mtc_mujoco.bondgraph`."""
