"""Speed benchmarks and the peers run side by side with our solvers."""
