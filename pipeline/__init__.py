"""jumpwire: the tendon-driven jumping robot study as a config-driven, cached pipeline."""
