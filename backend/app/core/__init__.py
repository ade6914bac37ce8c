"""What every route shares: settings, errors and their handlers, dependencies, limits, answers."""
