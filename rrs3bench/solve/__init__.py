"""Making runs: the Solver interface and its registry, the runner that sends cases to worker
processes (isolate, worker), and finalize, which turns any backend's candidates into solutions
the same way for every solver."""
