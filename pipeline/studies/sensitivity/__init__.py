"""Morris screening of the paper's unknowns: which of them move the sweep's result."""
