"""Global sensitivity analysis (SALib's Sobol' and Morris) run through the sweep machinery."""
