"""A finished study written out: report.md, summary.json, tables, figures and recordings."""
