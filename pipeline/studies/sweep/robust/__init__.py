"""The sweep's robust stages: ensembles of the designs that may land, the robust set, its clusters, the
paper's means and the representatives' tolerance radii, written out as the report's "Robust designs"."""
