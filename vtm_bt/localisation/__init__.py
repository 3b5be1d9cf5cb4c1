"""Where am I on the taught path: location estimate, search-space pruning, forgetting, heading."""
