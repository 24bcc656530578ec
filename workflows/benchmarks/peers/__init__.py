"""Peers run side by side with our solvers, on the same meshes, spaces and forms, in one process.

    install     dolfiny 0.9.0 from PyPI into a cache outside the repository (never vendored)
    sampled     critical points of a path sampled at fixed steps (what a fixed-step peer gives)
    crisfield   dolfiny's Crisfield arc length on a dome
    newtonal    PETSc's own SNESNEWTONAL arc length on a dome (driven through ctypes)
    odeint      dolfiny's ODEInt2 generalized-α on the unfolding

workflows.benchmarks.peer_benchmark runs them against ours and writes results/benchmarks/peers/.
"""
