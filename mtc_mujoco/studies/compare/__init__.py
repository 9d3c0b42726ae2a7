"""The engines side by side: every engine's outputs against the bond graph, with stated
tolerances.
"""
