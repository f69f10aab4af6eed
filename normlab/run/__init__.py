"""Running experiments: training runs, Figure 2's experiments, the paper's claims, diagnostics, cost and progress."""
