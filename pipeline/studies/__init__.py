"""The studies, one package each (the sweep, the search, the calibration, ...): what a person works on.
Each runs on the shared packages below it and knows nothing of the others; an entry point composes them."""
