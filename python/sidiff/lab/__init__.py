"""The comparison lab: sidiff and other differentiators on the same data."""
