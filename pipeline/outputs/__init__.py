"""Files a person reads or looks at: figures, Rerun recordings and Markdown tables."""
