"""The search for a robot that lands: the Optuna search, its finalists, the winner in every engine, its report."""
