"""Full-order finite-element model of the torn spheroid."""
