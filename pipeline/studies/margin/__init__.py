"""One robot's tolerance margin: p per engine as every robust range is scaled, and which factor limits it."""
