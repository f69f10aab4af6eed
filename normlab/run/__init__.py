"""Running experiments: training runs, Figure 2's config, runs and result files, the paper's claims, diagnostics, cost and progress."""
