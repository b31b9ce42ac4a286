"""The simple model: a point mass on contact surfaces, fall indicator, support change."""
